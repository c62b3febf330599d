import type { FrameBitmap } from "./ZoomView";
import { loupeSource, pixelAt, videoToCanvas, type Point, type Size, type Viewport } from "./geometry";

/**
 * The phase-1 marks, drawn in canvas px. Sizes are given in CSS px and multiplied by the
 * device pixel ratio, so they look the same on every screen and at every zoom.
 */

export const QUERY_YELLOW = "#ffd400";
export const ANSWER_COLOUR = "#00e0ff";

/**
 * A big yellow arrow whose tip stops just short of `tip` (so the point itself stays visible),
 * coming diagonally from the side of the canvas with the most room.
 */
export function drawQueryArrow(ctx: CanvasRenderingContext2D, tip: Point, canvas: Size, dpr: number): void {
  const len = 84 * dpr;
  const gap = 9 * dpr;
  // (dx, dy) points from the arrow's tail to its tip.
  const dx = tip.x > canvas.width / 2 ? 1 : -1;
  const dy = tip.y > canvas.height / 2 ? 1 : -1;
  const ux = dx * Math.SQRT1_2;
  const uy = dy * Math.SQRT1_2;
  const end = { x: tip.x - ux * gap, y: tip.y - uy * gap };
  const start = { x: end.x - ux * len, y: end.y - uy * len };
  const head = 26 * dpr;
  const wing = 15 * dpr;
  const base = { x: end.x - ux * head, y: end.y - uy * head };
  const px = -uy;
  const py = ux;
  ctx.save();
  ctx.lineJoin = "round";
  ctx.lineCap = "round";
  // Shaft: dark outline under a yellow stroke, readable on any background.
  for (const [colour, width] of [
    ["rgba(0,0,0,0.85)", 12 * dpr],
    [QUERY_YELLOW, 7 * dpr],
  ] as const) {
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(start.x, start.y);
    ctx.lineTo(base.x, base.y);
    ctx.stroke();
  }
  ctx.beginPath();
  ctx.moveTo(end.x, end.y);
  ctx.lineTo(base.x + px * wing, base.y + py * wing);
  ctx.lineTo(base.x - px * wing, base.y - py * wing);
  ctx.closePath();
  ctx.fillStyle = QUERY_YELLOW;
  ctx.strokeStyle = "rgba(0,0,0,0.85)";
  ctx.lineWidth = 2.5 * dpr;
  ctx.fill();
  ctx.stroke();
  // A thin ring around the exact point.
  ring(ctx, tip, 5 * dpr, QUERY_YELLOW, dpr);
  ctx.restore();
}

/** The object's bounding box [x0, y0, x1, y1] (video px), dashed yellow. */
export function drawBBox(ctx: CanvasRenderingContext2D, bbox: readonly number[], vp: Viewport, dpr: number): void {
  const [x0, y0, x1, y1] = bbox;
  if (x0 === undefined || y0 === undefined || x1 === undefined || y1 === undefined) return;
  const a = videoToCanvas({ x: x0, y: y0 }, vp);
  const b = videoToCanvas({ x: x1, y: y1 }, vp);
  ctx.save();
  ctx.setLineDash([8 * dpr, 5 * dpr]);
  ctx.lineWidth = 4 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.6)";
  ctx.strokeRect(a.x, a.y, b.x - a.x, b.y - a.y);
  ctx.lineWidth = 2 * dpr;
  ctx.strokeStyle = QUERY_YELLOW;
  ctx.strokeRect(a.x, a.y, b.x - a.x, b.y - a.y);
  ctx.restore();
}

/** The worker's answer: a ring with a centre dot and short ticks, not hiding the pixel. */
export function drawAnswerMarker(ctx: CanvasRenderingContext2D, p: Point, dpr: number): void {
  ctx.save();
  ring(ctx, p, 9 * dpr, ANSWER_COLOUR, dpr);
  const t0 = 12 * dpr;
  const t1 = 18 * dpr;
  for (const [sx, sy] of [
    [1, 0],
    [-1, 0],
    [0, 1],
    [0, -1],
  ] as const) {
    line(ctx, { x: p.x + sx * t0, y: p.y + sy * t0 }, { x: p.x + sx * t1, y: p.y + sy * t1 }, ANSWER_COLOUR, dpr);
  }
  ctx.fillStyle = ANSWER_COLOUR;
  ctx.beginPath();
  ctx.arc(p.x, p.y, 1.6 * dpr, 0, Math.PI * 2);
  ctx.fill();
  ctx.restore();
}

export interface LoupeSpec {
  bitmap: FrameBitmap;
  video: Size;
  /** Pointer position in video px. */
  at: Point;
  /** Where the loupe's centre goes, canvas px. */
  centre: Point;
  diameter: number;
  /** The view's scale (canvas px per video px). */
  viewScale: number;
  /** Canvas px per video px inside the loupe. */
  loupeScale: number;
  dpr: number;
  /** Answer already placed on this frame, video px. */
  answer?: Point | null;
}

/**
 * A round magnifier: nearest-neighbour pixels around the pointer, a crosshair on the exact
 * pointer position and an outline of the pixel a click would choose.
 */
export function drawLoupe(ctx: CanvasRenderingContext2D, s: LoupeSpec): void {
  const { diameter: d, centre: c, dpr } = s;
  const src = loupeSource(s.at, d, s.viewScale, s.loupeScale / s.viewScale);
  const k = d / src.width; // canvas px per video px inside the loupe
  const toLoupe = (p: Point): Point => ({ x: c.x - d / 2 + (p.x - src.x) * k, y: c.y - d / 2 + (p.y - src.y) * k });
  const sx = s.bitmap.width / s.video.width;
  const sy = s.bitmap.height / s.video.height;
  ctx.save();
  ctx.beginPath();
  ctx.arc(c.x, c.y, d / 2, 0, Math.PI * 2);
  ctx.closePath();
  ctx.fillStyle = "#111418";
  ctx.fill();
  ctx.clip();
  ctx.imageSmoothingEnabled = false;
  try {
    ctx.drawImage(s.bitmap, src.x * sx, src.y * sy, src.width * sx, src.height * sy, c.x - d / 2, c.y - d / 2, d, d);
  } catch {
    // bitmap closed: leave the loupe empty this time
  }
  const px = pixelAt(s.at, s.video);
  const tl = toLoupe({ x: px.col, y: px.row });
  ctx.lineWidth = 1.5 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.8)";
  ctx.strokeRect(tl.x - dpr, tl.y - dpr, k + 2 * dpr, k + 2 * dpr);
  ctx.strokeStyle = "#ffffff";
  ctx.strokeRect(tl.x, tl.y, k, k);
  // Crosshair through the pointer, with a gap over the chosen pixel.
  const p = toLoupe(s.at);
  const gap = k / 2 + 4 * dpr;
  for (const [a, b] of [
    [{ x: c.x - d / 2, y: p.y }, { x: p.x - gap, y: p.y }],
    [{ x: p.x + gap, y: p.y }, { x: c.x + d / 2, y: p.y }],
    [{ x: p.x, y: c.y - d / 2 }, { x: p.x, y: p.y - gap }],
    [{ x: p.x, y: p.y + gap }, { x: p.x, y: c.y + d / 2 }],
  ] as const) {
    line(ctx, a, b, "#ff3b6b", dpr);
  }
  if (s.answer) {
    const a = toLoupe(s.answer);
    ring(ctx, a, Math.max(5 * dpr, k * 0.7), ANSWER_COLOUR, dpr);
  }
  ctx.restore();
  ctx.save();
  ctx.beginPath();
  ctx.arc(c.x, c.y, d / 2, 0, Math.PI * 2);
  ctx.lineWidth = 3 * dpr;
  ctx.strokeStyle = "#ffffff";
  ctx.stroke();
  ctx.lineWidth = 1 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.7)";
  ctx.stroke();
  ctx.restore();
}

/** Where a loupe goes: up and right of the pointer, flipped to stay on the canvas. */
export function loupePlacement(pointer: Point, diameter: number, canvas: Size, margin: number): Point {
  const off = diameter / 2 + margin;
  let x = pointer.x + off;
  let y = pointer.y - off;
  if (x + diameter / 2 > canvas.width) x = pointer.x - off;
  if (y - diameter / 2 < 0) y = pointer.y + off;
  return {
    x: Math.min(Math.max(x, diameter / 2), canvas.width - diameter / 2),
    y: Math.min(Math.max(y, diameter / 2), canvas.height - diameter / 2),
  };
}

function ring(ctx: CanvasRenderingContext2D, p: Point, r: number, colour: string, dpr: number): void {
  ctx.beginPath();
  ctx.arc(p.x, p.y, r, 0, Math.PI * 2);
  ctx.lineWidth = 4 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.75)";
  ctx.stroke();
  ctx.lineWidth = 2 * dpr;
  ctx.strokeStyle = colour;
  ctx.stroke();
}

function line(ctx: CanvasRenderingContext2D, a: Point, b: Point, colour: string, dpr: number): void {
  ctx.beginPath();
  ctx.moveTo(a.x, a.y);
  ctx.lineTo(b.x, b.y);
  ctx.lineWidth = 3.5 * dpr;
  ctx.strokeStyle = "rgba(0,0,0,0.7)";
  ctx.stroke();
  ctx.lineWidth = 1.5 * dpr;
  ctx.strokeStyle = colour;
  ctx.stroke();
}
