import {
  backingStoreSize,
  clientToVideo,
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
 * backing-store px: canvas = video × scale + offset) and `data-video-width/height`.
 */
export class FrameView {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private video: Size;
  private vp: Viewport = { scale: 1, offsetX: 0, offsetY: 0 };
  private bitmap: FrameBitmap | null = null;
  private index: number | null = null;
  private readonly resizeObserver: ResizeObserver | null = null;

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
    this.paint();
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
