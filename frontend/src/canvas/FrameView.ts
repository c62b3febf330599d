import {
  backingStoreSize,
  clientToVideo,
  cssTransform,
  fitContain,
  frameRect,
  type Point,
  type Size,
  type Viewport,
} from "./geometry";

/** Anything drawImage accepts and that knows its size (ImageBitmap, canvas, image). */
export type FrameBitmap = CanvasImageSource & { width: number; height: number };

/**
 * Draws one frame bitmap into a <canvas>, scaled to fit with its aspect kept, at the device's
 * pixel density. The canvas element exposes what it shows for tests and tools:
 * `data-frame` (frame index drawn), `data-scale`, `data-offset-x`, `data-offset-y` (viewport in
 * backing-store px: canvas = video × scale + offset), the same in CSS px of the canvas box
 * (`data-css-scale-x/y`, `data-css-offset-x/y`) and `data-video-width/height`.
 */
export class FrameView {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private video: Size;
  private vp: Viewport = { scale: 1, offsetX: 0, offsetY: 0 };
  private bitmap: FrameBitmap | null = null;
  private index: number | null = null;
  private readonly resizeObserver: ResizeObserver | null = null;
  private readonly viewportListeners = new Set<(store: Size, vp: Viewport) => void>();

  constructor(canvas: HTMLCanvasElement, video: Size) {
    const ctx = canvas.getContext("2d", { alpha: false });
    if (!ctx) throw new Error("2D canvas is not available");
    this.canvas = canvas;
    this.ctx = ctx;
    this.video = video;
    this.canvas.dataset.videoWidth = String(video.width);
    this.canvas.dataset.videoHeight = String(video.height);
    if (typeof ResizeObserver !== "undefined") {
      this.resizeObserver = new ResizeObserver(() => {
        this.resize();
      });
      this.resizeObserver.observe(canvas);
    }
    this.resize();
  }

  get viewport(): Viewport {
    return this.vp;
  }

  /** Backing-store size of the canvas. */
  get store(): Size {
    return { width: this.canvas.width, height: this.canvas.height };
  }

  /** Called after every resize with the new store size and viewport (layers drawn on top). */
  onViewport(listener: (store: Size, vp: Viewport) => void): () => void {
    this.viewportListeners.add(listener);
    return () => {
      this.viewportListeners.delete(listener);
    };
  }

  /** Index of the frame currently on the canvas, or null before the first draw. */
  get frameIndex(): number | null {
    return this.index;
  }

  /** Match the backing store to the CSS box × devicePixelRatio and redraw. */
  resize(): void {
    const rect = this.canvas.getBoundingClientRect();
    const store = backingStoreSize(
      { width: rect.width, height: rect.height },
      typeof window === "undefined" ? 1 : window.devicePixelRatio,
    );
    if (this.canvas.width !== store.width || this.canvas.height !== store.height) {
      this.canvas.width = store.width;
      this.canvas.height = store.height;
    }
    this.vp = fitContain(this.video, store);
    const d = this.canvas.dataset;
    d.scale = String(this.vp.scale);
    d.offsetX = String(this.vp.offsetX);
    d.offsetY = String(this.vp.offsetY);
    // The same transform in CSS px of the canvas box, for tests that move a real mouse.
    const css = cssTransform(this.vp, rect, store);
    d.cssScaleX = String(css.scaleX);
    d.cssScaleY = String(css.scaleY);
    d.cssOffsetX = String(css.offsetX);
    d.cssOffsetY = String(css.offsetY);
    this.paint();
    for (const l of this.viewportListeners) l(this.store, this.vp);
  }

  /** Show `bitmap` as frame `index`. */
  draw(bitmap: FrameBitmap, index: number): void {
    this.bitmap = bitmap;
    this.index = index;
    this.paint();
  }

  /** Pointer position (client px) → video px, for clicks on the frame. */
  clientToVideo(client: Point): Point {
    const rect = this.canvas.getBoundingClientRect();
    return clientToVideo(client, rect, { width: this.canvas.width, height: this.canvas.height }, this.vp);
  }

  dispose(): void {
    this.resizeObserver?.disconnect();
    this.viewportListeners.clear();
    this.bitmap = null;
  }

  private paint(): void {
    const { ctx, canvas } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#111418";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!this.bitmap) return;
    const r = frameRect(this.video, this.vp);
    // Crisp pixels from 2× up, where single-pixel precision becomes visible; smooth below.
    ctx.imageSmoothingEnabled = this.vp.scale < 2;
    ctx.imageSmoothingQuality = "high";
    try {
      ctx.drawImage(this.bitmap, 0, 0, this.bitmap.width, this.bitmap.height, r.x, r.y, r.width, r.height);
    } catch {
      // A bitmap closed under us (evicted): leave the background until the next frame.
      return;
    }
    if (this.index !== null) canvas.dataset.frame = String(this.index);
  }
}
