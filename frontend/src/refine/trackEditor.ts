import type { AssistAnswer, AssistBody } from "../api/refineApi";
import { UndoHistory } from "./history";
import { PROVENANCE, provenanceCodes, provenanceLists, type ProvenanceCode, type ProvenanceLists } from "./provenance";

/**
 * The refiner's track while it is being edited: one (x, y, visible) per frame, the edits that
 * changed it (each one undo step) and which frames differ from where this pass started. Pure:
 * no DOM, no network.
 *
 * Positions are video pixels kept on a 1/256-px grid: every value is then exact in the
 * float32 the server stores (a click maps to the same number on both sides), far finer than
 * any annotator can point. The query frame is fixed: its point defines the track.
 *
 * Each frame also has a provenance (provenance.ts): a hand edit makes it human, an assist makes
 * it an unconfirmed proposal (or marks it not filled), a confirm makes a proposal confirmed.
 * Every change records the provenance before and after, so undo restores it with the point.
 */

export interface TrackPoint {
  x: number;
  y: number;
  visible: boolean;
}

/** A frame's point and where it came from. */
export interface FrameState extends TrackPoint {
  provenance: ProvenanceCode;
}

export interface FrameChange {
  t: number;
  before: FrameState;
  after: FrameState;
}

/** What assist proposed for one frame (x/y null where it has none). */
export type Proposal = AssistAnswer["frames"][number];

export type Keyframe = AssistBody["keyframes"][number];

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

export type Refusal = "query-frame" | "outside" | "hidden" | "unchanged" | "not-proposed";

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
  /** The provenance of `points` (default: every frame human). */
  provenance?: Partial<ProvenanceLists> | null;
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
  private readonly prov: Uint8Array;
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
    this.prov = provenanceCodes(this.numFrames, options.provenance);
    this.prov[this.queryFrame] = PROVENANCE.human;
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

  provenance(t: number): ProvenanceCode {
    return (this.prov[t] ?? PROVENANCE.human) as ProvenanceCode;
  }

  /** Read-only views for drawing (no copies: the canvas reads them every frame). */
  get arrays(): { xs: Float64Array; ys: Float64Array; vis: Uint8Array; provenance: Uint8Array } {
    return { xs: this.xs, ys: this.ys, vis: this.vis, provenance: this.prov };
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
    return this.change(t, "Place the point", () => ({ ...this.clamp(x, y), visible: true, provenance: PROVENANCE.human }));
  }

  /** Move the point by (dx, dy) video pixels (arrow keys); a hidden point does not move. */
  nudge(t: number, dx: number, dy: number): EditResult {
    const p = this.point(t);
    if (!p.visible) return { edit: null, refused: "hidden" };
    return this.change(t, "Move the point", () => ({ ...this.clamp(p.x + dx, p.y + dy), visible: true, provenance: PROVENANCE.human }));
  }

  /** Hidden ↔ visible; the position stays (a hidden frame keeps its last known position). */
  toggleVisible(t: number): EditResult {
    const p = this.point(t);
    return this.change(t, p.visible ? "Mark hidden" : "Mark visible", () => ({ x: p.x, y: p.y, visible: !p.visible, provenance: PROVENANCE.human }));
  }

  /** Several frames at once by hand, as one undo step (they become human). */
  setMany(label: string, points: ReadonlyMap<number, TrackPoint>): EditResult {
    const next = new Map<number, FrameState>();
    for (const [t, p] of points) next.set(t, { ...this.clamp(p.x, p.y), visible: p.visible, provenance: PROVENANCE.human });
    return this.commitMany(label, next);
  }

  /**
   * An assist's answer as one undo step: proposed frames take the proposal (visible,
   * unconfirmed); frames it could not fill keep their point and are marked not filled;
   * keyframes and the query frame stay as they are.
   */
  applyProposals(label: string, proposals: readonly Proposal[]): EditResult {
    const next = new Map<number, FrameState>();
    for (const p of proposals) {
      const t = p.frame;
      if (p.status === "keyframe" || t === this.queryFrame) continue;
      if (p.status === "proposed" && p.x !== null && p.y !== null && Number.isFinite(p.x) && Number.isFinite(p.y)) {
        next.set(t, { ...this.clamp(p.x, p.y), visible: true, provenance: PROVENANCE.unconfirmed });
      } else {
        next.set(t, { ...this.point(t), provenance: PROVENANCE.notFilled });
      }
    }
    return this.commitMany(label, next);
  }

  /** Confirm the unconfirmed proposals among `frames` as they are (one undo step). */
  confirm(frames: readonly number[]): EditResult {
    const next = new Map<number, FrameState>();
    for (const t of frames) {
      if (this.prov[t] === PROVENANCE.unconfirmed) next.set(t, { ...this.point(t), provenance: PROVENANCE.confirmed });
    }
    if (next.size === 0) return { edit: null, refused: "not-proposed" };
    return this.commitMany(next.size === 1 ? "Confirm the proposal" : `Confirm ${String(next.size)} proposals`, next);
  }

  /**
   * The frames assist works between, in frame order: the query frame, every frame a person
   * changed by hand in this pass, and every confirmed proposal (a person checked it).
   * Unconfirmed proposals, frames marked not filled and untouched frames are not keyframes.
   */
  keyframes(): Keyframe[] {
    const out: Keyframe[] = [];
    for (let t = 0; t < this.numFrames; t++) {
      const c = this.prov[t];
      const key = t === this.queryFrame || c === PROVENANCE.confirmed || (c === PROVENANCE.human && this.isEdited(t));
      if (key) out.push({ frame: t, x: this.xs[t] ?? 0, y: this.ys[t] ?? 0, visible: this.vis[t] === 1 });
    }
    return out;
  }

  /** Frames of [start, end] with the given provenance. */
  framesWith(code: ProvenanceCode, start = 0, end = this.numFrames - 1): number[] {
    const out: number[] = [];
    for (let t = Math.max(0, start); t <= Math.min(end, this.numFrames - 1); t++) if (this.prov[t] === code) out.push(t);
    return out;
  }

  /** The provenance as the server and the draft take it. */
  provenanceWire(): Required<ProvenanceLists> {
    return provenanceLists(this.prov);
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
  reset(points: readonly WirePoint[], provenance?: Partial<ProvenanceLists> | null): void {
    const codes = provenanceCodes(this.numFrames, provenance);
    codes[this.queryFrame] = PROVENANCE.human;
    for (let t = 0; t < this.numFrames; t++) {
      const p = points[t];
      if (!p) continue;
      this.write(t, { x: p[0], y: p[1], visible: p[2], provenance: (codes[t] ?? 0) as ProvenanceCode });
      this.base.xs[t] = p[0];
      this.base.ys[t] = p[1];
      this.base.vis[t] = p[2] ? 1 : 0;
    }
    this.history.clear();
    this.changed(null);
  }

  private state(t: number): FrameState {
    return { ...this.point(t), provenance: this.provenance(t) };
  }

  private change(t: number, label: string, next: () => FrameState): EditResult {
    if (t === this.queryFrame) return { edit: null, refused: "query-frame" };
    if (t < 0 || t >= this.numFrames) return { edit: null, refused: "outside" };
    const before = this.state(t);
    const after = next();
    if (sameState(before, after)) return { edit: null, refused: "unchanged" };
    return { edit: this.commit({ label, changes: [{ t, before, after }] }) };
  }

  private commitMany(label: string, states: ReadonlyMap<number, FrameState>): EditResult {
    const changes: FrameChange[] = [];
    for (const [t, after] of [...states].sort((a, b) => a[0] - b[0])) {
      if (t === this.queryFrame || t < 0 || t >= this.numFrames) continue;
      const before = this.state(t);
      if (!sameState(before, after)) changes.push({ t, before, after });
    }
    if (changes.length === 0) return { edit: null, refused: "unchanged" };
    return { edit: this.commit({ label, changes }) };
  }

  private commit(edit: Edit): Edit {
    for (const c of edit.changes) this.write(c.t, c.after);
    this.history.push(edit);
    this.changed(edit);
    return edit;
  }

  private write(t: number, p: FrameState): void {
    this.xs[t] = p.x;
    this.ys[t] = p.y;
    this.vis[t] = p.visible ? 1 : 0;
    this.prov[t] = p.provenance;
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

function sameState(a: FrameState, b: FrameState): boolean {
  return a.x === b.x && a.y === b.y && a.visible === b.visible && a.provenance === b.provenance;
}
