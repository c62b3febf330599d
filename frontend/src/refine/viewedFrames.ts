/**
 * The frames the refiner has had on screen (a track is submitted only once all were viewed),
 * kept as a mask and sent as inclusive [first, last] ranges, as the server takes them.
 */
export class ViewedFrames {
  readonly numFrames: number;
  private readonly mask: Uint8Array;
  private count = 0;

  constructor(numFrames: number, ranges: readonly (readonly [number, number])[] = []) {
    this.numFrames = numFrames;
    this.mask = new Uint8Array(numFrames);
    for (const [a, b] of ranges) for (let t = Math.max(0, a); t <= Math.min(b, numFrames - 1); t++) this.add(t);
  }

  /** Mark frame t viewed; true when it was new. */
  add(t: number): boolean {
    if (t < 0 || t >= this.numFrames || this.mask[t] === 1) return false;
    this.mask[t] = 1;
    this.count += 1;
    return true;
  }

  has(t: number): boolean {
    return this.mask[t] === 1;
  }

  get size(): number {
    return this.count;
  }

  get complete(): boolean {
    return this.count === this.numFrames;
  }

  /** The first frame not viewed yet, or -1. */
  firstMissing(): number {
    return this.mask.indexOf(0);
  }

  ranges(): [number, number][] {
    const out: [number, number][] = [];
    let start = -1;
    for (let t = 0; t <= this.numFrames; t++) {
      const on = t < this.numFrames && this.mask[t] === 1;
      if (on && start < 0) start = t;
      if (!on && start >= 0) {
        out.push([start, t - 1]);
        start = -1;
      }
    }
    return out;
  }
}
