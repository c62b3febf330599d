import { MARKER_RADIUS, MARKER_STYLES, markerPath, styleMask, type Marker } from "./annotations";
import type { FrameLoader } from "./FrameCache";
import { boxToCanvas, videoToCanvas, type Box, type Viewport } from "./geometry";

/**
 * Drawing of the annotation layer: plain functions over a 2D context, sizes in CSS px times
 * the canvas's pixel ratio `r`, positions through geometry only.
 */

export type BoxKind = "foreground" | "background";

export interface SamplingBox extends Box {
  kind: BoxKind;
}

const OUTLINE = "#0b0d10";
const SELECTED = "#ffffff";
const BOX_COLORS: Record<BoxKind, string> = { foreground: "#3ddc84", background: "#8fa8ff" };

/**
 * Mask overlays as the server sends them (RGBA PNG), restyled once per decoded frame into a
 * tinted fill with an opaque outline (styleMask). Without OffscreenCanvas they are used as is.
 */
export function maskOverlayLoader(urlFor: (t: number) => string): FrameLoader<ImageBitmap> {
  return async (t, signal) => {
    const response = await fetch(urlFor(t), { signal, credentials: "same-origin" });
    if (!response.ok) throw new Error(`Mask ${String(t)}: HTTP ${String(response.status)}`);
    const raw = await createImageBitmap(await response.blob());
    if (typeof OffscreenCanvas === "undefined") return raw;
    const off = new OffscreenCanvas(raw.width, raw.height);
    const ctx = off.getContext("2d");
    if (!ctx) return raw;
    ctx.drawImage(raw, 0, 0);
    raw.close();
    const image = ctx.getImageData(0, 0, off.width, off.height);
    styleMask(image.data, off.width, off.height);
    ctx.putImageData(image, 0, 0);
    return off.transferToImageBitmap();
  };
}

/** Sampling boxes: a light tint, a solid (foreground) or dashed (background) edge, "FG 1" / "BG 1". */
export function drawBoxes(ctx: CanvasRenderingContext2D, boxes: readonly SamplingBox[], vp: Viewport, r: number): void {
  const count: Record<BoxKind, number> = { foreground: 0, background: 0 };
  for (const b of boxes) {
    const c = boxToCanvas(b, vp);
    const color = BOX_COLORS[b.kind];
    count[b.kind] += 1;
    ctx.fillStyle = color;
    ctx.globalAlpha = 0.14;
    ctx.fillRect(c.x, c.y, c.width, c.height);
    ctx.globalAlpha = 1;
    ctx.lineWidth = 2 * r;
    ctx.strokeStyle = color;
    ctx.setLineDash(b.kind === "background" ? [6 * r, 4 * r] : []);
    ctx.strokeRect(c.x, c.y, c.width, c.height);
    ctx.setLineDash([]);
    const label = `${b.kind === "foreground" ? "FG" : "BG"} ${String(count[b.kind])}`;
    ctx.font = `700 ${String(12 * r)}px system-ui, sans-serif`;
    ctx.textBaseline = "top";
    ctx.lineWidth = 3 * r;
    ctx.strokeStyle = OUTLINE;
    ctx.strokeText(label, c.x + 4 * r, c.y + 4 * r);
    ctx.fillText(label, c.x + 4 * r, c.y + 4 * r);
  }
}

/** The selected query's object box, dashed in the object's colour over a dark dash. */
export function drawBbox(ctx: CanvasRenderingContext2D, m: Marker, vp: Viewport, r: number): void {
  if (!m.bbox) return;
  const [x0, y0, x1, y1] = m.bbox;
  const c = boxToCanvas({ x0, y0, x1, y1 }, vp);
  ctx.lineWidth = 1.5 * r;
  ctx.setLineDash([5 * r, 4 * r]);
  ctx.strokeStyle = OUTLINE;
  ctx.strokeRect(c.x, c.y, c.width, c.height);
  ctx.lineDashOffset = 4.5 * r;
  ctx.strokeStyle = m.objectColor ?? SELECTED;
  ctx.strokeRect(c.x, c.y, c.width, c.height);
  ctx.lineDashOffset = 0;
  ctx.setLineDash([]);
}

/**
 * One query marker centred on its video position: the kind's shape, opaque fill, dark outline;
 * a white ring when selected, a dashed ring when labelled. The centre pixel is always the fill.
 */
export function drawMarker(ctx: CanvasRenderingContext2D, m: Marker, vp: Viewport, r: number, selected: boolean): void {
  const style = MARKER_STYLES[m.kind];
  const c = videoToCanvas(m, vp);
  const size = MARKER_RADIUS * r;
  if (selected) {
    ctx.beginPath();
    ctx.arc(c.x, c.y, size * 2.1, 0, 2 * Math.PI);
    ctx.lineWidth = 4 * r;
    ctx.strokeStyle = OUTLINE;
    ctx.stroke();
    ctx.lineWidth = 2 * r;
    ctx.strokeStyle = SELECTED;
    ctx.stroke();
  }
  ctx.beginPath();
  const pts = markerPath(style.shape, c, size);
  if (pts.length === 0) {
    ctx.arc(c.x, c.y, size, 0, 2 * Math.PI);
  } else {
    pts.forEach((p, i) => {
      if (i === 0) ctx.moveTo(p.x, p.y);
      else ctx.lineTo(p.x, p.y);
    });
    ctx.closePath();
  }
  ctx.fillStyle = style.color;
  ctx.fill();
  ctx.lineWidth = 1.5 * r;
  ctx.strokeStyle = OUTLINE;
  ctx.stroke();
  if (m.labelled) {
    ctx.beginPath();
    ctx.arc(c.x, c.y, size * 1.65, 0, 2 * Math.PI);
    ctx.lineWidth = 1.5 * r;
    ctx.setLineDash([2.5 * r, 2 * r]);
    ctx.strokeStyle = SELECTED;
    ctx.stroke();
    ctx.setLineDash([]);
  }
}
