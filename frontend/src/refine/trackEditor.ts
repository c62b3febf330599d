import { UndoHistory } from "./history";

/**
 * The refiner's track while it is being edited: one (x, y, visible) per frame, the edits that
 * changed it (each one undo step) and which frames differ from where this pass started. Pure:
 * no DOM, no network.
 *
 * Positions are video pixels kept on a 1/256-px grid: every value is then exact in the
 * float32 the server stores (a click maps to the same number on both sides), far finer than
 * any annotator can point. The query frame is fixed: its point defines the track.
 */

export interface TrackPoint {
  x: number;
  y: number;
  visible: boolean;
}

export interface FrameChange {
  t: number;
  before: TrackPoint;
  after: TrackPoint;
}

/** One undo step: the frames one action changed. */
export interface Edit {
  label: string;
  changes: FrameChange[];
}

export type WirePoint = readonly [number, number, boolean];

export const GRID = 256;

export function quantize(v: number): number {
  return Math.round(v * GRID) / GRID;
}

export type Refusal = "query-frame" | "outside" | "hidden" | "unchanged";

export interface EditResult {
  edit: Edit | null;
  refused?: Refusal;
}

export interface TrackEditorOptions {
  width: number;
  height: number;
  queryFrame: number;
  /** Undo steps kept. */
  historyLimit?: number;
}

export class TrackEditor {
  readonly numFrames: number;
  readonly width: number;
  readonly height: number;
  readonly queryFrame: number;
  readonly history: UndoHistory<Edit>;
  private readonly xs: Float64Array;
  private readonly ys: Float64Array;
  private readonly vis: Uint8Array;
  private readonly base: { xs: Float64Array; ys: Float64Array; vis: Uint8Array };
  private changeCount = 0;
  private readonly listeners = new Set<(edit: Edit | null) => void>();

  /**
   * `points`: the state to edit; `base`: where this pass started (for "edited in this pass"),
   * the same as `points` unless a draft is restored.
   */
  constructor(points: readonly WirePoint[], options: TrackEditorOptions, base: readonly WirePoint[] = points) {
    this.numFrames = points.length;
    this.width = options.width;
    this.height = options.height;
    this.queryFrame = options.queryFrame;
    this.history = new UndoHistory<Edit>(options.historyLimit ?? 2000);
    this.xs = Float64Array.from(points, (p) => p[0]);
    this.ys = Float64Array.from(points, (p) => p[1]);
    this.vis = Uint8Array.from(points, (p) => (p[2] ? 1 : 0));
    this.base = {
      xs: Float64Array.from(base, (p) => p[0]),
      ys: Float64Array.from(base, (p) => p[1]),
      vis: Uint8Array.from(base, (p) => (p[2] ? 1 : 0)),
    };
  }

  /** Grows with every change (edits, undo, redo): a cheap "did anything change" key. */
  get version(): number {
    return this.changeCount;
  }

  point(t: number): TrackPoint {
    return { x: this.xs[t] ?? NaN, y: this.ys[t] ?? NaN, visible: this.vis[t] === 1 };
  }

  /** Read-only views for drawing (no copies: the canvas reads them every frame). */
  get arrays(): { xs: Float64Array; ys: Float64Array; vis: Uint8Array } {
    return { xs: this.xs, ys: this.ys, vis: this.vis };
  }

  onChange(listener: (edit: Edit | null) => void): () => void {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  }

  /** Put the point at (x, y) in frame t and mark it visible (a click). */
  place(t: number, x: number, y: number): EditResult {
    if (!(x >= 0 && y >= 0 && x < this.width && y < this.height)) return { edit: null, refused: "outside" };
    return this.change(t, "Place the point", () => ({ ...this.clamp(x, y), visible: true }));
  }

  /** Move the point by (dx, dy) video pixels (arrow keys); a hidden point does not move. */
  nudge(t: number, dx: number, dy: number): EditResult {
    const p = this.point(t);
    if (!p.visible) return { edit: null, refused: "hidden" };
    return this.change(t, "Move the point", () => ({ ...this.clamp(p.x + dx, p.y + dy), visible: true }));
  }

  /** Hidden ↔ visible; the position stays (a hidden frame keeps its last known position). */
  toggleVisible(t: number): EditResult {
    const p = this.point(t);
    return this.change(t, p.visible ? "Mark hidden" : "Mark visible", () => ({ x: p.x, y: p.y, visible: !p.visible }));
  }

  /** Several frames at once, as one undo step (e.g. filling a span). */
  setMany(label: string, points: ReadonlyMap<number, TrackPoint>): EditResult {
    const changes: FrameChange[] = [];
    for (const [t, after] of points) {
      if (t === this.queryFrame || t < 0 || t >= this.numFrames) continue;
      const before = this.point(t);
      const next = { ...this.clamp(after.x, after.y), visible: after.visible };
      if (!samePoint(before, next)) changes.push({ t, before, after: next });
    }
    if (changes.length === 0) return { edit: null, refused: "unchanged" };
    return { edit: this.commit({ label, changes }) };
  }

  undo(): Edit | null {
    const edit = this.history.undo();
    if (!edit) return null;
    for (const c of [...edit.changes].reverse()) this.write(c.t, c.before);
    this.changed(edit);
    return edit;
  }

  redo(): Edit | null {
    const edit = this.history.redo();
    if (!edit) return null;
    for (const c of edit.changes) this.write(c.t, c.after);
    this.changed(edit);
    return edit;
  }

  /** Frames whose point differs from where this pass started. */
  editedFrames(): number[] {
    const out: number[] = [];
    for (let t = 0; t < this.numFrames; t++) {
      if (this.xs[t] !== this.base.xs[t] || this.ys[t] !== this.base.ys[t] || this.vis[t] !== this.base.vis[t]) out.push(t);
    }
    return out;
  }

  isEdited(t: number): boolean {
    return this.xs[t] !== this.base.xs[t] || this.ys[t] !== this.base.ys[t] || this.vis[t] !== this.base.vis[t];
  }

  /** The track as the server takes it: [x, y, visible] per frame. */
  toWire(): WirePoint[] {
    const out: WirePoint[] = new Array<WirePoint>(this.numFrames);
    for (let t = 0; t < this.numFrames; t++) out[t] = [this.xs[t] ?? 0, this.ys[t] ?? 0, this.vis[t] === 1];
    return out;
  }

  /** The state at the start of this pass, in wire form (kept with a draft). */
  baseWire(): WirePoint[] {
    const out: WirePoint[] = new Array<WirePoint>(this.numFrames);
    for (let t = 0; t < this.numFrames; t++) out[t] = [this.base.xs[t] ?? 0, this.base.ys[t] ?? 0, this.base.vis[t] === 1];
    return out;
  }

  /** Replace everything (a reload of the server's head after a conflict): no undo across it. */
  reset(points: readonly WirePoint[]): void {
    for (let t = 0; t < this.numFrames; t++) {
      const p = points[t];
      if (!p) continue;
      this.write(t, { x: p[0], y: p[1], visible: p[2] });
      this.base.xs[t] = p[0];
      this.base.ys[t] = p[1];
      this.base.vis[t] = p[2] ? 1 : 0;
    }
    this.history.clear();
    this.changed(null);
  }

  private change(t: number, label: string, next: () => TrackPoint): EditResult {
    if (t === this.queryFrame) return { edit: null, refused: "query-frame" };
    if (t < 0 || t >= this.numFrames) return { edit: null, refused: "outside" };
    const before = this.point(t);
    const after = next();
    if (samePoint(before, after)) return { edit: null, refused: "unchanged" };
    return { edit: this.commit({ label, changes: [{ t, before, after }] }) };
  }

  private commit(edit: Edit): Edit {
    for (const c of edit.changes) this.write(c.t, c.after);
    this.history.push(edit);
    this.changed(edit);
    return edit;
  }

  private write(t: number, p: TrackPoint): void {
    this.xs[t] = p.x;
    this.ys[t] = p.y;
    this.vis[t] = p.visible ? 1 : 0;
  }

  /** Inside the half-open frame [0, W) × [0, H), on the grid. */
  private clamp(x: number, y: number): { x: number; y: number } {
    const top = 1 / GRID;
    return {
      x: quantize(Math.min(Math.max(x, 0), this.width - top)),
      y: quantize(Math.min(Math.max(y, 0), this.height - top)),
    };
  }

  private changed(edit: Edit | null): void {
    this.changeCount += 1;
    for (const l of this.listeners) l(edit);
  }
}

function samePoint(a: TrackPoint, b: TrackPoint): boolean {
  return a.x === b.x && a.y === b.y && a.visible === b.visible;
}
