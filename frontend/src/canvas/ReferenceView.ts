import type { FrameLoader } from "./FrameCache";
import { isAbortError } from "./FrameCache";
import { videoToCanvas, type Point, type Size } from "./geometry";
import { drawBBox, drawQueryArrow } from "./marks";
import { ZoomView } from "./ZoomView";

/**
 * The reference image: the query frame with a yellow arrow at the query point and the object's
 * box, at a zoom that follows the main view's, centred on the query point. Phase 1 shows it
 * beside the frame being labelled; the refiner's player keeps it below the timeline (against
 * drift).
 */

export interface ReferenceQuery {
  frame: number;
  x: number;
  y: number;
  bbox: readonly number[] | null;
}

export class ReferenceView {
  readonly view: ZoomView;
  private readonly query: ReferenceQuery;
  private readonly abort = new AbortController();
  private zoom = 1;
  private ready = false;
  private disposed = false;

  constructor(
    canvas: HTMLCanvasElement,
    video: Size,
    query: ReferenceQuery,
    load: FrameLoader<ImageBitmap>,
    events: { drawn?: () => void; error?: (frame: number, err: unknown) => void } = {},
  ) {
    this.query = query;
    // The resize callback also runs inside the ZoomView constructor, before `view` is set.
    this.view = new ZoomView(canvas, video, {
      onResize: () => {
        if (this.ready) this.view.zoomOn(this.zoom, this.point);
      },
    });
    this.view.decorate = (ctx, vp, dpr) => {
      if (this.query.bbox) drawBBox(ctx, this.query.bbox, vp, dpr);
      drawQueryArrow(ctx, videoToCanvas(this.point, vp), this.view.store, dpr);
    };
    this.view.clear("Loading the reference frame…");
    this.ready = true;
    load(query.frame, this.abort.signal).then(
      (bitmap) => {
        if (this.disposed) return;
        this.view.draw(bitmap, query.frame);
        events.drawn?.();
      },
      (err: unknown) => {
        if (isAbortError(err) || this.disposed) return;
        this.view.clear("The reference frame could not be loaded.");
        events.error?.(query.frame, err);
      },
    );
  }

  get point(): Point {
    return { x: this.query.x, y: this.query.y };
  }

  /** Show the reference at `zoom` (the main view's), centred on the query point. */
  follow(zoom: number): void {
    this.zoom = zoom;
    this.view.zoomOn(zoom, this.point);
  }

  resize(): void {
    this.view.resize();
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.abort.abort();
    this.view.dispose();
  }
}
