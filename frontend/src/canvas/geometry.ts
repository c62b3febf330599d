/**
 * Coordinate maths between the three spaces the canvas deals with. Pure functions, no DOM.
 *
 *  - video px:   the original frame's pixels, raster convention of FORMATS.md: (0, 0) is the
 *                top-left corner of the top-left pixel, so pixel (row i, col j) has its centre
 *                at (x, y) = (j + 0.5, i + 0.5). Points are (x, y).
 *  - canvas px:  the canvas backing store (CSS px × devicePixelRatio); what drawImage uses.
 *  - client px:  CSS pixels of pointer events, relative to the viewport.
 */

export interface Point {
  x: number;
  y: number;
}

export interface Size {
  width: number;
  height: number;
}

/** Where the frame lands on the canvas: canvas = video × scale + offset. */
export interface Viewport {
  scale: number;
  offsetX: number;
  offsetY: number;
}

export interface PixelIndex {
  row: number;
  col: number;
}

/** Largest scale at which the whole frame fits the canvas, centred (letterbox / pillarbox). */
export function fitContain(video: Size, canvas: Size): Viewport {
  if (video.width <= 0 || video.height <= 0 || canvas.width <= 0 || canvas.height <= 0) {
    return { scale: 1, offsetX: 0, offsetY: 0 };
  }
  const scale = Math.min(canvas.width / video.width, canvas.height / video.height);
  return {
    scale,
    offsetX: (canvas.width - video.width * scale) / 2,
    offsetY: (canvas.height - video.height * scale) / 2,
  };
}

export function videoToCanvas(p: Point, vp: Viewport): Point {
  return { x: p.x * vp.scale + vp.offsetX, y: p.y * vp.scale + vp.offsetY };
}

export function canvasToVideo(p: Point, vp: Viewport): Point {
  return { x: (p.x - vp.offsetX) / vp.scale, y: (p.y - vp.offsetY) / vp.scale };
}

/** The rectangle (canvas px) the frame bitmap is drawn into. */
export function frameRect(video: Size, vp: Viewport): { x: number; y: number; width: number; height: number } {
  return {
    x: vp.offsetX,
    y: vp.offsetY,
    width: video.width * vp.scale,
    height: video.height * vp.scale,
  };
}

/** Centre of pixel (row, col) in video px. */
export function pixelCentre(px: PixelIndex): Point {
  return { x: px.col + 0.5, y: px.row + 0.5 };
}

/**
 * The pixel that contains video point p (floor: (0.99, 0) lies in pixel (0, 0)). With `video`
 * the index is clamped into the frame, so the right/bottom edge maps to the last pixel.
 */
export function pixelAt(p: Point, video?: Size): PixelIndex {
  let row = Math.floor(p.y);
  let col = Math.floor(p.x);
  if (video) {
    row = Math.min(Math.max(row, 0), video.height - 1);
    col = Math.min(Math.max(col, 0), video.width - 1);
  }
  return { row, col };
}

export function isInsideFrame(p: Point, video: Size): boolean {
  return p.x >= 0 && p.y >= 0 && p.x < video.width && p.y < video.height;
}

/** Clamp a continuous point into [0, W] × [0, H]. */
export function clampToFrame(p: Point, video: Size): Point {
  return {
    x: Math.min(Math.max(p.x, 0), video.width),
    y: Math.min(Math.max(p.y, 0), video.height),
  };
}

/** Backing-store size for a CSS box at a device pixel ratio (at least 1×1). */
export function backingStoreSize(css: Size, devicePixelRatio: number): Size {
  const dpr = devicePixelRatio > 0 && Number.isFinite(devicePixelRatio) ? devicePixelRatio : 1;
  return {
    width: Math.max(1, Math.round(css.width * dpr)),
    height: Math.max(1, Math.round(css.height * dpr)),
  };
}

/**
 * Pointer position (client px) → video px. `rect` is the canvas's getBoundingClientRect(),
 * `store` its backing-store size; the ratio between them is the effective devicePixelRatio.
 */
export function clientToVideo(
  client: Point,
  rect: { left: number; top: number; width: number; height: number },
  store: Size,
  vp: Viewport,
): Point {
  const sx = rect.width > 0 ? store.width / rect.width : 1;
  const sy = rect.height > 0 ? store.height / rect.height : 1;
  return canvasToVideo({ x: (client.x - rect.left) * sx, y: (client.y - rect.top) * sy }, vp);
}

/** Inverse of clientToVideo, for placing DOM overlays (tooltips, loupes) over the canvas. */
export function videoToClient(
  p: Point,
  rect: { left: number; top: number; width: number; height: number },
  store: Size,
  vp: Viewport,
): Point {
  const c = videoToCanvas(p, vp);
  const sx = store.width > 0 ? rect.width / store.width : 1;
  const sy = store.height > 0 ? rect.height / store.height : 1;
  return { x: rect.left + c.x * sx, y: rect.top + c.y * sy };
}

/**
 * Clamp into the half-open frame [0, W) × [0, H) that the server accepts for query points:
 * a point dragged past the right/bottom edge lands just inside it (1/256 px, exact in binary).
 */
export const INSIDE_EDGE = 1 / 256;
export function clampInsideFrame(p: Point, video: Size): Point {
  return {
    x: Math.min(Math.max(p.x, 0), video.width - INSIDE_EDGE),
    y: Math.min(Math.max(p.y, 0), video.height - INSIDE_EDGE),
  };
}

/** Effective devicePixelRatio of a canvas: backing-store px per CSS px (1 for an empty box). */
export function pixelRatio(rect: { width: number }, store: Size): number {
  return rect.width > 0 ? store.width / rect.width : 1;
}

/**
 * The viewport in CSS px of the canvas box: client = rect.left + video × scaleX + offsetX (and
 * the same in y). The two scales differ slightly when the box has fractional CSS size, since
 * the backing store is a whole number of pixels on each axis.
 */
export function cssTransform(
  vp: Viewport,
  rect: { width: number; height: number },
  store: Size,
): { scaleX: number; scaleY: number; offsetX: number; offsetY: number } {
  const rx = store.width > 0 ? rect.width / store.width : 1;
  const ry = store.height > 0 ? rect.height / store.height : 1;
  return { scaleX: vp.scale * rx, scaleY: vp.scale * ry, offsetX: vp.offsetX * rx, offsetY: vp.offsetY * ry };
}

/** An axis-aligned box [x0, x1) × [y0, y1) in video px. */
export interface Box {
  x0: number;
  y0: number;
  x1: number;
  y1: number;
}

/** Canvas-px rectangle of a video-px box. */
export function boxToCanvas(box: Box, vp: Viewport): { x: number; y: number; width: number; height: number } {
  const a = videoToCanvas({ x: box.x0, y: box.y0 }, vp);
  const b = videoToCanvas({ x: box.x1, y: box.y1 }, vp);
  return { x: a.x, y: a.y, width: b.x - a.x, height: b.y - a.y };
}

/**
 * The box spanned by two dragged corners (any order), clamped to the frame and snapped to
 * whole pixel edges, so that it covers exactly the pixels [x0, x1) × [y0, y1).
 */
export function boxFromCorners(a: Point, b: Point, video: Size): Box {
  const p = clampToFrame(a, video);
  const q = clampToFrame(b, video);
  return {
    x0: Math.round(Math.min(p.x, q.x)),
    y0: Math.round(Math.min(p.y, q.y)),
    x1: Math.round(Math.max(p.x, q.x)),
    y1: Math.round(Math.max(p.y, q.y)),
  };
}

export function clampFrameIndex(t: number, numFrames: number): number {
  if (numFrames <= 0 || !Number.isFinite(t)) return 0;
  return Math.min(Math.max(Math.trunc(t), 0), numFrames - 1);
}

// ---- zoom and pan --------------------------------------------------------------------------
// A zoomed view is described by `zoom` (a multiple of the fit-to-canvas scale) and `centre`
// (the video point shown at the canvas centre). Everything else (scale, offsets, click mapping)
// follows from that through the one Viewport, so a zoomed click maps exactly like an unzoomed one.

export interface ZoomState {
  zoom: number;
  centre: Point;
}

export interface ZoomLimits {
  min: number;
  max: number;
}

export const DEFAULT_ZOOM_LIMITS: ZoomLimits = { min: 1, max: 32 };

function clamp(v: number, lo: number, hi: number): number {
  return Math.min(Math.max(v, lo), hi);
}

/** The unzoomed state: the whole frame, centred. */
export function fitState(video: Size): ZoomState {
  return { zoom: 1, centre: { x: video.width / 2, y: video.height / 2 } };
}

/**
 * Keep as much frame on the canvas as possible: along an axis where the scaled frame is larger
 * than the canvas no background shows at the edges; where it is smaller it is centred.
 */
export function clampCentre(centre: Point, video: Size, canvas: Size, scale: number): Point {
  const halfW = canvas.width / (2 * scale);
  const halfH = canvas.height / (2 * scale);
  return {
    x: video.width <= 2 * halfW ? video.width / 2 : clamp(centre.x, halfW, video.width - halfW),
    y: video.height <= 2 * halfH ? video.height / 2 : clamp(centre.y, halfH, video.height - halfH),
  };
}

/** Viewport of a zoom state: scale = fit scale × zoom, `centre` at the canvas centre (clamped). */
export function zoomedViewport(video: Size, canvas: Size, state: ZoomState): Viewport {
  const fit = fitContain(video, canvas);
  if (state.zoom === 1) return fit;
  const scale = fit.scale * state.zoom;
  const c = clampCentre(state.centre, video, canvas, scale);
  return { scale, offsetX: canvas.width / 2 - c.x * scale, offsetY: canvas.height / 2 - c.y * scale };
}

/** The state normalised the way zoomedViewport shows it (zoom in limits, centre clamped). */
export function normaliseZoom(state: ZoomState, video: Size, canvas: Size, limits = DEFAULT_ZOOM_LIMITS): ZoomState {
  const zoom = clamp(state.zoom, limits.min, limits.max);
  if (zoom === 1) return fitState(video);
  const scale = fitContain(video, canvas).scale * zoom;
  return { zoom, centre: clampCentre(state.centre, video, canvas, scale) };
}

/**
 * Multiply the zoom by `factor`, keeping the video point under `anchor` (canvas px) under it,
 * as far as the clamping allows (at the frame's edges the frame stops instead of the point).
 */
export function zoomAbout(
  state: ZoomState,
  video: Size,
  canvas: Size,
  anchor: Point,
  factor: number,
  limits = DEFAULT_ZOOM_LIMITS,
): ZoomState {
  const vp = zoomedViewport(video, canvas, state);
  const p = canvasToVideo(anchor, vp);
  const zoom = clamp(state.zoom * factor, limits.min, limits.max);
  if (zoom === 1) return fitState(video);
  const scale = fitContain(video, canvas).scale * zoom;
  const centre = { x: p.x + (canvas.width / 2 - anchor.x) / scale, y: p.y + (canvas.height / 2 - anchor.y) / scale };
  return { zoom, centre: clampCentre(centre, video, canvas, scale) };
}

/** Drag the image by (dx, dy) canvas px (the image follows the pointer). */
export function panBy(state: ZoomState, video: Size, canvas: Size, dx: number, dy: number): ZoomState {
  const vp = zoomedViewport(video, canvas, state);
  const centre = { x: state.centre.x - dx / vp.scale, y: state.centre.y - dy / vp.scale };
  return { zoom: state.zoom, centre: clampCentre(centre, video, canvas, vp.scale) };
}

/** Zoom to `zoom` with video point `p` at the canvas centre (clamped). */
export function zoomTo(video: Size, canvas: Size, zoom: number, p: Point, limits = DEFAULT_ZOOM_LIMITS): ZoomState {
  return normaliseZoom({ zoom, centre: p }, video, canvas, limits);
}

/**
 * Zoom factor of one wheel event: smooth for trackpads (small pixel deltas), about ×1.2 per
 * mouse-wheel notch (deltaY ≈ 100 px). deltaMode 1 = lines, 2 = pages.
 */
export function wheelZoomFactor(deltaY: number, deltaMode = 0): number {
  const px = deltaMode === 1 ? deltaY * 16 : deltaMode === 2 ? deltaY * 400 : deltaY;
  return Math.exp(-clamp(px, -300, 300) * 0.0018);
}

/** Pointer position (client px) → canvas backing-store px. */
export function clientToCanvas(
  client: Point,
  rect: { left: number; top: number; width: number; height: number },
  store: Size,
): Point {
  const sx = rect.width > 0 ? store.width / rect.width : 1;
  const sy = rect.height > 0 ? store.height / rect.height : 1;
  return { x: (client.x - rect.left) * sx, y: (client.y - rect.top) * sy };
}

/**
 * The answer for a click at video point p: exactly where the click was, in video pixels
 * (sub-pixel; zooming in gives the precision), or null outside the frame.
 */
export function clickAnswer(p: Point, video: Size): Point | null {
  return isInsideFrame(p, video) ? { x: p.x, y: p.y } : null;
}


/**
 * The video-px square a loupe of `diameter` canvas px magnifying `magnification` × the current
 * view scale shows around p: drawImage(bitmap, src…, dest…) copies it into the loupe circle.
 */
export function loupeSource(p: Point, diameter: number, viewScale: number, magnification: number): {
  x: number;
  y: number;
  width: number;
  height: number;
} {
  const side = diameter / (viewScale * magnification);
  return { x: p.x - side / 2, y: p.y - side / 2, width: side, height: side };
}
