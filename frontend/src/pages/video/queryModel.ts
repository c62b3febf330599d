/**
 * Pure helpers of the query tools: counts per object and kind, the sampling form, report
 * wording. No React, no HTTP; tested with tables of values.
 */
import type { Marker } from "../../canvas";
import {
  QUERY_KINDS,
  type BoxCoords,
  type BoxSamplingParams,
  type QueryKind,
  type QueryPoint,
  type SamplingParams,
  type SkippedObject,
  type VideoObject,
} from "../../api/queriesApi";

export function toMarkers(queries: readonly QueryPoint[], objects: readonly VideoObject[]): Marker[] {
  const colour = new Map(objects.map((o) => [o.id, o.color]));
  return queries.map((q) => ({
    id: q.id,
    kind: q.kind,
    frame: q.frame,
    x: q.x,
    y: q.y,
    bbox: q.bbox,
    labelled: q.labelled,
    objectColor: q.object_id === null ? null : (colour.get(q.object_id) ?? null),
  }));
}

export interface CountRow {
  /** Object id, or null for queries on no object. */
  objectId: number | null;
  name: string;
  color: string | null;
  moving: boolean | null;
  counts: Record<QueryKind, number>;
  total: number;
}

const zero = (): Record<QueryKind, number> => ({ gradient: 0, random: 0, background: 0, manual: 0 });

/**
 * One row per object (every object, even with no queries, in label order), one for queries on
 * no object (background and hand-placed points outside every mask) when there are any, and
 * the totals.
 */
export function countByObjectAndKind(
  queries: readonly QueryPoint[],
  objects: readonly VideoObject[],
): { rows: CountRow[]; totals: CountRow } {
  const rows = new Map<number | null, CountRow>();
  for (const o of [...objects].sort((a, b) => a.label - b.label)) {
    rows.set(o.id, { objectId: o.id, name: o.name, color: o.color, moving: o.is_moving, counts: zero(), total: 0 });
  }
  const totals: CountRow = { objectId: null, name: "All queries", color: null, moving: null, counts: zero(), total: 0 };
  for (const q of queries) {
    let row = rows.get(q.object_id);
    if (!row) {
      const name = q.object_id === null ? "No object" : `object ${String(q.object_label ?? q.object_id)}`;
      row = { objectId: q.object_id, name, color: null, moving: null, counts: zero(), total: 0 };
      rows.set(q.object_id, row);
    }
    row.counts[q.kind] += 1;
    row.total += 1;
    totals.counts[q.kind] += 1;
    totals.total += 1;
  }
  const list = [...rows.values()];
  // "No object" last, whatever order the queries came in.
  list.sort((a, b) => Number(a.objectId === null) - Number(b.objectId === null));
  return { rows: list, totals };
}

/** Frames that hold queries, ascending, with how many each. */
export function queryFrames(queries: readonly QueryPoint[]): { frame: number; count: number }[] {
  const by = new Map<number, number>();
  for (const q of queries) by.set(q.frame, (by.get(q.frame) ?? 0) + 1);
  return [...by].sort((a, b) => a[0] - b[0]).map(([frame, count]) => ({ frame, count }));
}

// ---- the sampling form -----------------------------------------------------------------

/** Text of every field, as typed; empty optional fields mean "none" / "the most allowed". */
export interface SamplingForm {
  seed: string;
  everyK: string;
  fractions: string;
  pointsPerArea: string;
  cap: string;
  sobelThreshold: string;
  interiorMargin: string;
  backgroundMaxShare: string;
  backgroundPoints: string;
}

/** The paper's parameters (ITTO §3.2): what the server uses when a field is left out. */
export const PAPER_DEFAULTS: SamplingForm = {
  seed: "0",
  everyK: "",
  fractions: "",
  pointsPerArea: "50",
  cap: "",
  sobelThreshold: "20",
  interiorMargin: "10",
  backgroundMaxShare: "0.2",
  backgroundPoints: "",
};

/** The settings the paper used per source dataset. */
export const SAMPLING_PRESETS: { name: string; description: string; form: SamplingForm }[] = [
  { name: "DAVIS / MOSE", description: "frame 0, no cap", form: PAPER_DEFAULTS },
  { name: "LVOS", description: "every 100 frames, cap 5", form: { ...PAPER_DEFAULTS, everyK: "100", cap: "5" } },
  { name: "Ego4D", description: "¼, ½, ¾ of the length, cap 10", form: { ...PAPER_DEFAULTS, fractions: "0.25, 0.5, 0.75", cap: "10" } },
];

export type Parsed<T> = { ok: true; value: T } | { ok: false; error: string };

function num(text: string, field: string, opts: { integer?: boolean; min?: number; max?: number; below?: number }): number {
  const t = text.trim();
  const v = Number(t);
  if (t === "" || !Number.isFinite(v)) throw new Error(`${field} must be a number.`);
  if (opts.integer && !Number.isInteger(v)) throw new Error(`${field} must be a whole number.`);
  if (opts.min !== undefined && v < opts.min) throw new Error(`${field} must be at least ${String(opts.min)}.`);
  if (opts.max !== undefined && v > opts.max) throw new Error(`${field} must be at most ${String(opts.max)}.`);
  if (opts.below !== undefined && v >= opts.below) throw new Error(`${field} must be below ${String(opts.below)}.`);
  return v;
}

function optional(text: string, parse: (t: string) => number): number | null {
  return text.trim() === "" ? null : parse(text);
}

/** Comma- or space-separated numbers ("0.25, 0.5" or "0 24 48"). */
export function parseNumberList(text: string): number[] {
  return text
    .split(/[\s,;]+/)
    .filter((t) => t !== "")
    .map((t) => {
      const v = Number(t);
      if (!Number.isFinite(v)) throw new Error(`"${t}" is not a number.`);
      return v;
    });
}

export function parseSamplingForm(f: SamplingForm): Parsed<SamplingParams> {
  try {
    const fractions = parseNumberList(f.fractions);
    if (fractions.some((x) => x < 0 || x >= 1)) throw new Error("Fractions must lie in [0, 1), e.g. 0.25, 0.5, 0.75.");
    return {
      ok: true,
      value: {
        seed: num(f.seed, "Seed", { integer: true, min: 0 }),
        every_k: optional(f.everyK, (t) => num(t, "Every K frames", { integer: true, min: 1 })),
        fractions,
        points_per_area: num(f.pointsPerArea, "Points per frame area", { integer: true, min: 0 }),
        cap: optional(f.cap, (t) => num(t, "Cap", { integer: true, min: 1 })),
        sobel_threshold: num(f.sobelThreshold, "Sobel threshold τ", { min: 0 }),
        interior_margin: num(f.interiorMargin, "Interior margin", { min: 0 }),
        background_max_share: num(f.backgroundMaxShare, "Background share", { min: 0, below: 1 }),
        background_points: optional(f.backgroundPoints, (t) => num(t, "Background points", { integer: true, min: 0 })),
      },
    };
  } catch (err) {
    return { ok: false, error: (err as Error).message };
  }
}

export interface BoxForm {
  n: string;
  foregroundShare: string;
  seed: string;
  /** Empty: the frames that have boxes. */
  queryFrames: string;
}

export const BOX_DEFAULTS: BoxForm = { n: "20", foregroundShare: "0.8", seed: "0", queryFrames: "" };

type DrawnBox = { kind: "foreground" | "background"; x0: number; y0: number; x1: number; y1: number };

/** Frames that have boxes, ascending, with how many each. */
export function framesWithBoxes(boxes: ReadonlyMap<number, readonly DrawnBox[]>): { frame: number; count: number }[] {
  return [...boxes]
    .filter(([, list]) => list.length > 0)
    .map(([frame, list]) => ({ frame, count: list.length }))
    .sort((a, b) => a.frame - b.frame);
}

/** The frame with boxes nearest to `t` (the earlier one on a tie), to copy boxes from. */
export function nearestFrameWithBoxes(boxes: ReadonlyMap<number, readonly DrawnBox[]>, t: number): number | null {
  let best: number | null = null;
  for (const { frame } of framesWithBoxes(boxes)) {
    if (frame !== t && (best === null || Math.abs(frame - t) < Math.abs(best - t))) best = frame;
  }
  return best;
}

const frameList = (frames: readonly number[]) => frames.map(String).join(", ");

/**
 * The box sampler's request: each query frame with the boxes drawn on it. A query frame without
 * boxes of its own is refused here with the same rule as the server (objects move: a box drawn
 * on one frame says nothing about another).
 */
export function parseBoxForm(f: BoxForm, boxes: ReadonlyMap<number, readonly DrawnBox[]>, numFrames: number): Parsed<BoxSamplingParams> {
  try {
    const drawn = framesWithBoxes(boxes).map((x) => x.frame);
    const typed = parseNumberList(f.queryFrames);
    const frames = [...new Set(typed.length > 0 ? typed : drawn)].sort((a, b) => a - b);
    if (frames.length === 0) throw new Error("Draw boxes on a frame first (or give query frames).");
    for (const t of frames) {
      if (!Number.isInteger(t) || t < 0 || t >= numFrames) throw new Error(`Query frame ${String(t)} is outside 0–${String(numFrames - 1)}.`);
    }
    const n = num(f.n, "Number of points", { integer: true, min: 1, max: 10_000 });
    const share = num(f.foregroundShare, "Foreground share", { min: 0, max: 1 });
    const needsForeground = Math.floor(share * n + 0.5) > 0;
    const stray = drawn.filter((t) => !frames.includes(t));
    if (stray.length > 0) {
      throw new Error(`Frame ${frameList(stray)} has boxes but is not a query frame: add it to the query frames or remove its boxes.`);
    }
    const lacking = frames.filter((t) => !(boxes.get(t) ?? []).some((b) => !needsForeground || b.kind === "foreground"));
    if (lacking.length > 0 && (needsForeground || drawn.length > 0)) {
      throw new Error(
        `Query frame ${frameList(lacking)} has no ${needsForeground ? "foreground " : ""}boxes of its own. Objects move: draw boxes there, or copy another frame's boxes and adjust them.`,
      );
    }
    const coords = (list: readonly DrawnBox[], kind: DrawnBox["kind"]) =>
      list.filter((b) => b.kind === kind).map((b) => [b.x0, b.y0, b.x1, b.y1] as BoxCoords);
    return {
      ok: true,
      value: {
        n,
        foreground_share: share,
        seed: num(f.seed, "Seed", { integer: true, min: 0 }),
        query_frames: frames,
        frame_boxes: frames
          .filter((t) => (boxes.get(t) ?? []).length > 0)
          .map((t) => ({ frame: t, foreground: coords(boxes.get(t) ?? [], "foreground"), background: coords(boxes.get(t) ?? [], "background") })),
      },
    };
  } catch (err) {
    return { ok: false, error: (err as Error).message };
  }
}

// ---- report wording --------------------------------------------------------------------

export function skipReason(reason: SkippedObject["reason"]): string {
  return reason === "no_interior" ? "too small to have an interior" : "absent";
}

export function kindLabel(kind: QueryKind): string {
  return kind.charAt(0).toUpperCase() + kind.slice(1);
}

export { QUERY_KINDS };
