/**
 * Pure pieces of the annotation layer: how each query kind is drawn, which marker a pointer
 * hits, where a dragged marker lands. No DOM; every coordinate change goes through geometry.
 */
import { clampInsideFrame, videoToCanvas, type Box, type Point, type Size, type Viewport } from "./geometry";

export type MarkerKind = "gradient" | "random" | "background" | "manual";
export type MarkerShape = "diamond" | "circle" | "square" | "triangle";

export interface MarkerStyle {
  shape: MarkerShape;
  /** Fill colour (opaque, so tests can read it back from the canvas). */
  color: string;
  label: string;
}

/**
 * One shape and one colour per kind: the shape alone tells the kinds apart (colour-blind
 * safe, and readable over any object colour of the mask overlay), the colour helps at a glance.
 */
export const MARKER_STYLES: Readonly<Record<MarkerKind, MarkerStyle>> = {
  gradient: { shape: "diamond", color: "#ff7a1a", label: "Gradient" },
  random: { shape: "circle", color: "#1fb8ff", label: "Random" },
  background: { shape: "square", color: "#f4f4f4", label: "Background" },
  manual: { shape: "triangle", color: "#ff3d9a", label: "Manual" },
};

export const MARKER_KINDS = Object.keys(MARKER_STYLES) as MarkerKind[];

/** Sizes in CSS px; the layer multiplies them by the canvas's pixel ratio. */
export const MARKER_RADIUS = 6;
export const HIT_RADIUS = 10;
/** A press that moves less than this (CSS px) is a click, not a drag. */
export const DRAG_THRESHOLD = 3;

export interface Marker {
  id: number;
  kind: MarkerKind;
  frame: number;
  x: number;
  y: number;
  bbox: readonly [number, number, number, number] | null;
  labelled: boolean;
  /** Colour of the query's object (for its bbox), when it has one. */
  objectColor?: string | null;
}

/** Markers of frame t (drawn at full strength and hit-testable) and of the other frames. */
export function splitByFrame<M extends Pick<Marker, "frame">>(markers: readonly M[], t: number | null): { current: M[]; others: M[] } {
  const current: M[] = [];
  const others: M[] = [];
  for (const m of markers) (m.frame === t ? current : others).push(m);
  return { current, others };
}

/**
 * The marker under a pointer at canvas px `pointer`: the nearest one within `radius` canvas
 * px; on equal distance the one drawn last (on top) wins. `markers` are in drawing order.
 */
export function hitTest<M extends Pick<Marker, "x" | "y">>(markers: readonly M[], pointer: Point, vp: Viewport, radius: number): M | null {
  let best: M | null = null;
  let bestDist = Infinity;
  for (const m of markers) {
    const c = videoToCanvas(m, vp);
    const d = Math.hypot(c.x - pointer.x, c.y - pointer.y);
    if (d <= radius && d <= bestDist) {
      best = m;
      bestDist = d;
    }
  }
  return best;
}

/** Where a drag started: the marker's position and the pointer's, both in video px. */
export interface DragStart {
  marker: Point;
  pointer: Point;
}

/**
 * The marker follows the pointer by the same displacement (no jump to the cursor when grabbed
 * off-centre), and stays inside the frame the server accepts.
 */
export function dragTo(start: DragStart, pointer: Point, video: Size): Point {
  return clampInsideFrame(
    { x: start.marker.x + (pointer.x - start.pointer.x), y: start.marker.y + (pointer.y - start.pointer.y) },
    video,
  );
}

/** True once a press has moved far enough (in CSS px) to count as a drag. */
export function isDrag(from: Point, to: Point, threshold = DRAG_THRESHOLD): boolean {
  return Math.hypot(to.x - from.x, to.y - from.y) >= threshold;
}

/** Canvas-px vertices (or centre and radius) of a marker shape, for drawing and for tests. */
export function markerPath(shape: MarkerShape, centre: Point, r: number): Point[] {
  const { x, y } = centre;
  switch (shape) {
    case "diamond":
      return [
        { x, y: y - r * 1.25 },
        { x: x + r * 1.25, y },
        { x, y: y + r * 1.25 },
        { x: x - r * 1.25, y },
      ];
    case "square":
      return [
        { x: x - r, y: y - r },
        { x: x + r, y: y - r },
        { x: x + r, y: y + r },
        { x: x - r, y: y + r },
      ];
    case "triangle":
      // Centroid on the point, so the point is inside the filled area.
      return [
        { x, y: y - r * 1.35 },
        { x: x + r * 1.2, y: y + r * 0.8 },
        { x: x - r * 1.2, y: y + r * 0.8 },
      ];
    case "circle":
      return [];
  }
}

/** Alpha of a mask's fill and of its outline in the overlay (0–255). */
export const MASK_FILL_ALPHA = 100;
export const MASK_EDGE_ALPHA = 255;

/**
 * Restyle an RGBA mask overlay in place (each object in its colour, background transparent):
 * object pixels on the object's boundary (a 4-neighbour of another colour or background) become
 * opaque, the rest translucent, so each object reads as a crisp outline over a light tint
 * whatever the frame shows underneath. The frame's edge is not a boundary.
 */
export function styleMask(data: Uint8ClampedArray, width: number, height: number, fill = MASK_FILL_ALPHA, edge = MASK_EDGE_ALPHA): void {
  // One 32-bit compare per neighbour (a whole RGBA pixel), against a copy of the original.
  const src = new Uint32Array(data.buffer.slice(data.byteOffset, data.byteOffset + width * height * 4));
  for (let y = 0; y < height; y++) {
    const row = y * width;
    for (let x = 0; x < width; x++) {
      const i = row + x;
      if (data[i * 4 + 3] === 0) continue;
      const v = src[i];
      const boundary =
        (x > 0 && src[i - 1] !== v) ||
        (x < width - 1 && src[i + 1] !== v) ||
        (y > 0 && src[i - width] !== v) ||
        (y < height - 1 && src[i + width] !== v);
      data[i * 4 + 3] = boundary ? edge : fill;
    }
  }
}

/** Index of the topmost box (drawn last) that holds video point `p`, or -1. */
export function boxAt(boxes: readonly Box[], p: Point): number {
  for (let i = boxes.length - 1; i >= 0; i--) {
    const b = boxes[i];
    if (b && p.x >= b.x0 && p.x < b.x1 && p.y >= b.y0 && p.y < b.y1) return i;
  }
  return -1;
}

/**
 * A box moved by (dx, dy) video px, snapped to whole pixels and kept inside the frame with its
 * size unchanged (a box pushed against an edge stops there).
 */
export function translateBox<B extends Box>(box: B, dx: number, dy: number, video: Size): B {
  const w = box.x1 - box.x0;
  const h = box.y1 - box.y0;
  const x0 = Math.min(Math.max(Math.round(box.x0 + dx), 0), Math.max(0, video.width - w));
  const y0 = Math.min(Math.max(Math.round(box.y0 + dy), 0), Math.max(0, video.height - h));
  return { ...box, x0, y0, x1: x0 + w, y1: y0 + h };
}
