/**
 * A bounded number of decodes at a time, most urgent first (frameDecoder.worker.ts: two).
 *
 * The browser decodes a createImageBitmap() call on a thread pool of its own, so a worker that
 * starts every fetched frame's decode at once runs up to four JPEG decodes in parallel — on a
 * two-core machine they take the cores from the page and the compositor, and the frame a key
 * asked for is painted late. One at a time, though, a 1080p decode (≈ 24 ms on the bench
 * machine under load) barely keeps up with a held key's 30 repeats a second; two keep up
 * with room to spare. Fetches still overlap (they wait on the network, not a core); a
 * fetched frame waits here until a slot is free, and the frame asked for first (the lowest
 * id: FrameCache asks for the cursor first, then the nearest frames) goes next. A job
 * cancelled while it waits is never decoded.
 */

export interface DecodeJob<I, O> {
  input: I;
  cancelled: () => boolean;
  done: (result: { output: O } | { error: unknown } | { cancelled: true }) => void;
}

export class DecodeQueue<I, O> {
  private readonly waiting = new Map<number, DecodeJob<I, O>>();
  private running = 0;

  constructor(
    private readonly decode: (input: I) => Promise<O>,
    private readonly slots = 1,
  ) {}

  /** Decode `job.input` when a slot is free and no job with a lower id waits. */
  add(id: number, job: DecodeJob<I, O>): void {
    this.waiting.set(id, job);
    this.next();
  }

  /** Jobs waiting for a slot (not the ones decoding). */
  get pending(): number {
    return this.waiting.size;
  }

  private next(): void {
    while (this.running < this.slots && this.waiting.size > 0) {
      let first = Infinity;
      for (const id of this.waiting.keys()) if (id < first) first = id;
      const job = this.waiting.get(first);
      this.waiting.delete(first);
      if (!job) return;
      if (job.cancelled()) {
        job.done({ cancelled: true });
        continue;
      }
      this.running += 1;
      this.decode(job.input).then(
        (output) => {
          this.running -= 1;
          job.done({ output });
          this.next();
        },
        (error: unknown) => {
          this.running -= 1;
          job.done({ error });
          this.next();
        },
      );
    }
  }
}
