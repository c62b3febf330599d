import { PROVENANCE } from "../refine/provenance";
import { videoToCanvas, type Point, type Viewport } from "./geometry";

/**
 * Tracks drawn over a frame, in canvas px (sizes in CSS px × devicePixelRatio): the point at
 * the current frame — filled when visible, a hollow dashed ring when hidden — and a trail of
 * the neighbouring frames' visible positions, fading with distance, and where the phase-1
 * workers disagreed, a translucent disc as wide as the spread of their clicks. Shared by the
 * refiner's player, the review page and the admin's video page.
 *
 * An assist's unconfirmed proposal is drawn hollow (white fill, dashed outline, hollow trail
 * dots): machine-made until a person confirms it. A frame assist could not fill gets a dashed
 * warning ring around whatever point it holds.
 */

/** One track as arrays indexed by frame (the editor's own arrays: no copies). */
export interface DrawnTrack {
  id: number;
  colour: string;
  xs: ArrayLike<number>;
  ys: ArrayLike<number>;
  /** 1 = visible. */
  vis: ArrayLike<number>;
  /** Provenance codes per frame (refine/provenance.ts), if known: proposals are drawn apart. */
  provenance?: ArrayLike<number>;
  /** Spread (video px) of the phase-1 clicks per frame where several workers answered; NaN: none. */
  spread?: ArrayLike<number>;
}

/** A track given as (x, y, visible) per frame, as arrays for drawing. */
export function drawnTrack(
  id: number,
  colour: string,
  points: readonly (readonly [number, number, boolean])[],
  phase1?: { spread: readonly (number | null)[] | null; answers: readonly number[] | null },
): DrawnTrack {
  const track: DrawnTrack = {
    id,
    colour,
    xs: Float64Array.from(points, (p) => p[0]),
    ys: Float64Array.from(points, (p) => p[1]),
    vis: Uint8Array.from(points, (p) => (p[2] ? 1 : 0)),
  };
  const spread = phase1 ? answerSpread(points.length, phase1.spread, phase1.answers) : null;
  if (spread) track.spread = spread;
  return track;
}

/**
 * The spread to draw per frame: only where at least two workers answered and their clicks
 * differ (one click has no spread to show). Null when no frame has one.
 */
export function answerSpread(
  numFrames: number,
  spread: readonly (number | null)[] | null,
  answers: readonly number[] | null,
): Float64Array | null {
  if (!spread) return null;
  const out = new Float64Array(numFrames).fill(Number.NaN);
  let any = false;
  for (let t = 0; t < numFrames; t++) {
    const s = spread[t];
    if (s === null || s === undefined || !(s > 0) || (answers?.[t] ?? 0) < 2) continue;
    out[t] = s;
    any = true;
  }
  return any ? out : null;
}

export const TRACK_COLOURS = [
  "#00e0ff", "#ff5ca8", "#ffd400", "#7dff6a", "#ff8a3d", "#b388ff", "#4dd0e1", "#f06292",
  "#aed581", "#ffb74d", "#9575cd", "#e57373",
] as const;

export function trackColour(i: number): string {
  return TRACK_COLOURS[((i % TRACK_COLOURS.length) + TRACK_COLOURS.length) % TRACK_COLOURS.length] ?? "#00e0ff";
}

export interface TrackDrawOptions {
  frame: number;
  /** Frames on each side in the trail. */
  trail: number;
  selected: boolean;
  dpr: number;
}

export function drawTrack(ctx: CanvasRenderingContext2D, track: DrawnTrack, vp: Viewport, o: TrackDrawOptions): void {
  const n = track.xs.length;
  const t = o.frame;
  if (t < 0 || t >= n) return;
  const dpr = o.dpr;
  ctx.save();
  ctx.lineCap = "round";
  ctx.lineJoin = "round";
  // Trail: segments between consecutive visible frames, fading away from the current frame.
  if (o.trail > 0) {
    const lo = Math.max(0, t - o.trail);
    const hi = Math.min(n - 1, t + o.trail);
    let prev: Point | null = null;
    for (let f = lo; f <= hi; f++) {
      if (track.vis[f] !== 1) {
        prev = null;
        continue;
      }
      const p = videoToCanvas({ x: track.xs[f] ?? 0, y: track.ys[f] ?? 0 }, vp);
      const fade = 1 - Math.abs(f - t) / (o.trail + 1);
      if (prev) {
        ctx.globalAlpha = 0.25 + 0.6 * fade;
        ctx.strokeStyle = "rgba(0,0,0,0.6)";
        ctx.lineWidth = (o.selected ? 3.5 : 2.5) * dpr;
        ctx.beginPath();
        ctx.moveTo(prev.x, prev.y);
        ctx.lineTo(p.x, p.y);
        ctx.stroke();
        ctx.strokeStyle = track.colour;
        ctx.lineWidth = (o.selected ? 1.5 : 1) * dpr;
        ctx.stroke();
      }
      if (f !== t) {
        ctx.globalAlpha = 0.3 + 0.6 * fade;
        ctx.beginPath();
        if (track.provenance?.[f] === PROVENANCE.unconfirmed) {
          ctx.arc(p.x, p.y, (o.selected ? 2.4 : 1.8) * dpr, 0, Math.PI * 2);
          ctx.lineWidth = 1 * dpr;
          ctx.strokeStyle = track.colour;
          ctx.stroke();
        } else {
          ctx.arc(p.x, p.y, (o.selected ? 1.8 : 1.3) * dpr, 0, Math.PI * 2);
          ctx.fillStyle = track.colour;
          ctx.fill();
        }
      }
      prev = p;
    }
    ctx.globalAlpha = 1;
  }
  const p = videoToCanvas({ x: track.xs[t] ?? 0, y: track.ys[t] ?? 0 }, vp);
  const spread = track.spread?.[t] ?? Number.NaN;
  if (spread > 0) drawSpread(ctx, p, spread * vp.scale, track.colour, dpr);
  const code = track.provenance?.[t];
  if (code === PROVENANCE.notFilled) drawNotFilled(ctx, p, dpr);
  drawPointMark(ctx, p, track.vis[t] === 1, track.colour, dpr, o.selected, code === PROVENANCE.unconfirmed);
  ctx.restore();
}

export const NOT_FILLED_COLOUR = "#ff7a45";

/** Assist had no position for this frame: a dashed square around the (unchecked) point. */
function drawNotFilled(ctx: CanvasRenderingContext2D, p: Point, dpr: number): void {
  const r = 11 * dpr;
  ctx.save();
  ctx.setLineDash([4 * dpr, 3 * dpr]);
  ctx.lineWidth = 3.5 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.7)";
  ctx.strokeRect(p.x - r, p.y - r, 2 * r, 2 * r);
  ctx.lineWidth = 1.5 * dpr;
  ctx.strokeStyle = NOT_FILLED_COLOUR;
  ctx.strokeRect(p.x - r, p.y - r, 2 * r, 2 * r);
  ctx.restore();
}

/** The phase-1 clicks' spread: a translucent disc of radius `r` canvas px with a thin rim. */
export function drawSpread(ctx: CanvasRenderingContext2D, p: Point, r: number, colour: string, dpr: number): void {
  ctx.save();
  ctx.beginPath();
  ctx.arc(p.x, p.y, Math.max(r, 2 * dpr), 0, Math.PI * 2);
  ctx.globalAlpha = 0.18;
  ctx.fillStyle = colour;
  ctx.fill();
  ctx.globalAlpha = 0.75;
  ctx.setLineDash([4 * dpr, 3 * dpr]);
  ctx.lineWidth = 1 * dpr;
  ctx.strokeStyle = colour;
  ctx.stroke();
  ctx.restore();
}

/**
 * The point: a filled dot with four ticks (visible) or a dashed ring (hidden). The dot is
 * small, and the ticks stop short of it, so the pixel itself stays in view.
 */
export function drawPointMark(
  ctx: CanvasRenderingContext2D,
  p: Point,
  visible: boolean,
  colour: string,
  dpr: number,
  selected: boolean,
  proposed = false,
): void {
  const r = (selected ? 4 : 3) * dpr;
  ctx.save();
  if (proposed) ctx.setLineDash([2 * dpr, 2 * dpr]);
  if (visible) {
    ctx.beginPath();
    ctx.arc(p.x, p.y, r, 0, Math.PI * 2);
    ctx.fillStyle = proposed ? "rgba(255,255,255,0.85)" : colour;
    ctx.fill();
    ctx.lineWidth = 1.5 * dpr;
    ctx.strokeStyle = "rgba(0,0,0,0.85)";
    ctx.stroke();
    if (selected) {
      const a = 8 * dpr;
      const b = 15 * dpr;
      for (const [sx, sy] of [
        [1, 0],
        [-1, 0],
        [0, 1],
        [0, -1],
      ] as const) {
        ctx.beginPath();
        ctx.moveTo(p.x + sx * a, p.y + sy * a);
        ctx.lineTo(p.x + sx * b, p.y + sy * b);
        ctx.lineWidth = 3.5 * dpr;
        ctx.strokeStyle = "rgba(0,0,0,0.7)";
        ctx.stroke();
        ctx.lineWidth = 1.5 * dpr;
        ctx.strokeStyle = colour;
        ctx.stroke();
      }
    }
  } else {
    ctx.setLineDash([3 * dpr, 2.5 * dpr]);
    ctx.beginPath();
    ctx.arc(p.x, p.y, r + 3 * dpr, 0, Math.PI * 2);
    ctx.lineWidth = 3.5 * dpr;
    ctx.strokeStyle = "rgba(0,0,0,0.7)";
    ctx.stroke();
    ctx.lineWidth = 1.5 * dpr;
    ctx.strokeStyle = colour;
    ctx.stroke();
  }
  ctx.restore();
}
