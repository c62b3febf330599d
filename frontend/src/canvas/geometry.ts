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

export function clampFrameIndex(t: number, numFrames: number): number {
  if (numFrames <= 0 || !Number.isFinite(t)) return 0;
  return Math.min(Math.max(Math.trunc(t), 0), numFrames - 1);
}
