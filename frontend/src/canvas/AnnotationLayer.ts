import { drawBbox, drawBoxes, drawMarker, maskOverlayLoader, type BoxKind, type SamplingBox } from "./annotationDraw";
import {
  DRAG_THRESHOLD,
  HIT_RADIUS,
  boxAt,
  dragTo,
  hitTest,
  isDrag,
  splitByFrame,
  translateBox,
  type DragStart,
  type Marker,
} from "./annotations";
import { FrameCache, isAbortError, type FrameLoader } from "./FrameCache";
import { drawTrack, type DrawnTrack } from "./trackDraw";
import {
  boxFromCorners,
  clientToCanvas,
  clientToVideo,
  frameRect,
  isInsideFrame,
  pixelRatio,
  type Point,
  type Size,
  type Viewport,
} from "./geometry";

export { maskOverlayLoader, type BoxKind, type SamplingBox };

/**
 * The transparent canvas stacked over the frame canvas: the mask overlay, the tracks (drawn by
 * trackDraw, as in the refiner's player), the query markers, the sampling boxes, and the pointer
 * interaction on them (select, drag, add, draw a box).
 * It shares the frame view's viewport (set by FrameStage), so a marker sits exactly where the
 * frame pixel it names is drawn. Nothing is drawn into the frame canvas itself: that canvas
 * keeps showing only the frame (the stamp test and the benchmarks read it).
 *
 * For tests and tools the canvas exposes `data-frame` (frame whose queries are drawn),
 * `data-mask-frame` (frame whose mask is drawn, empty when none), `data-markers` (markers
 * drawn at full strength), `data-selected`, `data-mode`, `data-boxes` (boxes of the frame) and
 * `data-tracks` (tracks drawn at this frame).
 * Labelled queries are locked: they are selected by a click but never dragged.
 */

export type AnnotationMode = "view" | "select" | "add-query" | "draw-box";

export interface AnnotationLayers {
  masks: boolean;
  queries: boolean;
  /** Queries of other frames, dimmed and not editable (positions on another image). */
  otherFrames: boolean;
}

export interface AnnotationEvents {
  select: (id: number | null) => void;
  /** A click in add mode, in video px of the frame on screen. */
  add: (point: { frame: number; x: number; y: number }) => void;
  /** A marker was dropped at `to` (video px). */
  move: (id: number, to: Point) => void;
  /** A box drawn on `frame` in "draw-box" mode. */
  box: (box: SamplingBox, frame: number) => void;
  /** Box `index` of the boxes set on `frame` was dragged to `box`. */
  boxMove: (index: number, box: SamplingBox, frame: number) => void;
}

type Listeners = { [K in keyof AnnotationEvents]: Set<AnnotationEvents[K]> };

/** Drawn last, over everything else (the loupe), in canvas px. */
export type LayerDecorate = (ctx: CanvasRenderingContext2D, vp: Viewport, dpr: number) => void;

type Interaction =
  | { type: "press"; id: number; pointerId: number; client: Point; start: DragStart; dragging: boolean; at: Point; locked: boolean }
  | { type: "add"; pointerId: number; client: Point }
  | { type: "box"; pointerId: number; a: Point; b: Point }
  | { type: "box-move"; pointerId: number; index: number; client: Point; start: Point; at: SamplingBox; moved: boolean };

export class AnnotationLayer {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly video: Size & { numFrames: number };
  private store: Size = { width: 1, height: 1 };
  private vp: Viewport = { scale: 1, offsetX: 0, offsetY: 0 };
  private frame: number | null = null;
  private markers: Marker[] = [];
  private selected: number | null = null;
  /** Dropped positions shown until the next setMarkers() brings the server's answer. */
  private readonly dropped = new Map<number, Point>();
  private layers: AnnotationLayers = { masks: false, queries: true, otherFrames: false };
  /** Sampling boxes per frame: each frame shows (and moves) only its own. */
  private boxesByFrame: ReadonlyMap<number, readonly SamplingBox[]> = new Map();
  private boxKind: BoxKind = "foreground";
  private mode: AnnotationMode = "view";
  private interaction: Interaction | null = null;
  private tracks: readonly DrawnTrack[] = [];
  private tracksShown = true;
  decorate: LayerDecorate | null = null;
  private masks: FrameCache | null = null;
  /** Mask frames that failed to load from the current source: not asked for again. */
  private readonly maskFailed = new Set<number>();
  private readonly listeners: Listeners = { select: new Set(), add: new Set(), move: new Set(), box: new Set(), boxMove: new Set() };
  private readonly offs: (() => void)[] = [];

  constructor(canvas: HTMLCanvasElement, video: Size & { numFrames: number }) {
    const ctx = canvas.getContext("2d");
    if (!ctx) throw new Error("2D canvas is not available");
    this.canvas = canvas;
    this.ctx = ctx;
    this.video = video;
    this.listen("pointerdown", (e) => {
      this.onDown(e);
    });
    this.listen("pointermove", (e) => {
      this.onMove(e);
    });
    this.listen("pointerup", (e) => {
      this.onUp(e);
    });
    this.listen("pointercancel", () => {
      this.cancel();
    });
    this.canvas.dataset.mode = this.mode;
  }

  on<K extends keyof AnnotationEvents>(event: K, listener: AnnotationEvents[K]): () => void {
    this.listeners[event].add(listener);
    return () => {
      this.listeners[event].delete(listener);
    };
  }

  /** Backing-store size and viewport of the frame view underneath. */
  setViewport(store: Size, vp: Viewport): void {
    this.store = store;
    this.vp = vp;
    if (this.canvas.width !== store.width || this.canvas.height !== store.height) {
      this.canvas.width = store.width;
      this.canvas.height = store.height;
    }
    this.paint();
  }

  /** The frame now on screen. */
  setFrame(t: number): void {
    this.frame = t;
    this.cancel(false);
    this.paint();
  }

  setMarkers(markers: readonly Marker[]): void {
    this.markers = [...markers];
    this.dropped.clear();
    this.paint();
  }

  setSelected(id: number | null): void {
    this.selected = id;
    this.paint();
  }

  setLayers(layers: AnnotationLayers): void {
    this.layers = { ...layers };
    this.paint();
  }

  /** Tracks drawn under the queries (their arrays are read at every paint). */
  setTracks(tracks: readonly DrawnTrack[], shown = true): void {
    this.tracks = tracks;
    this.tracksShown = shown;
    this.paint();
  }

  redraw(): void {
    this.paint();
  }

  /**
   * What the pointer is doing now: moving a marker, drawing or moving a box, or a press that
   * may still become a click that adds a query (a drag pans instead); null when idle.
   */
  get activity(): "drag" | "box" | "press" | "add" | null {
    const i = this.interaction;
    if (!i) return null;
    if (i.type === "press") return i.dragging ? "drag" : "press";
    return i.type === "add" ? "add" : "box";
  }

  /** The sampling boxes of every frame (boxes belong to the frame they were drawn on). */
  setBoxes(boxes: ReadonlyMap<number, readonly SamplingBox[]>, drawKind: BoxKind): void {
    this.boxesByFrame = boxes;
    this.boxKind = drawKind;
    this.paint();
  }

  private get boxes(): readonly SamplingBox[] {
    return (this.frame === null ? undefined : this.boxesByFrame.get(this.frame)) ?? [];
  }

  setMode(mode: AnnotationMode): void {
    if (mode === this.mode) return;
    this.cancel(false);
    this.mode = mode;
    this.canvas.dataset.mode = mode;
    this.setCursor(mode === "add-query" || mode === "draw-box" ? "crosshair" : "default");
    this.paint();
  }

  /**
   * Where mask overlays come from (`null`: the video has none). A new `maskUrl` (e.g. with a
   * version after a re-import) drops every cached mask.
   */
  setMaskSource(maskUrl: ((t: number) => string) | null, load: (url: (t: number) => string) => FrameLoader<ImageBitmap> = maskOverlayLoader): void {
    this.masks?.dispose();
    this.maskFailed.clear();
    this.masks = maskUrl
      ? new FrameCache({ numFrames: this.video.numFrames, load: load(maskUrl), radius: 4, spare: 4, maxConcurrent: 2 })
      : null;
    this.paint();
  }

  /** Abandon a drag or a box in progress (the marker goes back). */
  cancel(repaint = true): void {
    if (!this.interaction) return;
    this.interaction = null;
    if (repaint) this.paint();
  }

  dispose(): void {
    for (const off of this.offs) off();
    this.masks?.dispose();
    this.masks = null;
    this.decorate = null;
    for (const set of Object.values(this.listeners) as Set<unknown>[]) set.clear();
  }

  // ---- interaction -----------------------------------------------------------------------

  private listen(type: "pointerdown" | "pointermove" | "pointerup" | "pointercancel", fn: (e: PointerEvent) => void): void {
    const handler = (e: Event) => {
      fn(e as PointerEvent);
    };
    this.canvas.addEventListener(type, handler);
    this.offs.push(() => {
      this.canvas.removeEventListener(type, handler);
    });
  }

  private ratio(): number {
    return pixelRatio(this.canvas.getBoundingClientRect(), this.store);
  }

  private toVideo(client: Point): Point {
    return clientToVideo(client, this.canvas.getBoundingClientRect(), this.store, this.vp);
  }

  private toCanvas(client: Point): Point {
    return clientToCanvas(client, this.canvas.getBoundingClientRect(), this.store);
  }

  /** Markers that can be hit, in drawing order (the selected one is drawn last, on top). */
  private editable(): Marker[] {
    if (!this.layers.queries) return [];
    const { current } = splitByFrame(this.markers, this.frame);
    return current.map((m) => this.placed(m)).sort((a, b) => Number(a.id === this.selected) - Number(b.id === this.selected));
  }

  private placed(m: Marker): Marker {
    const i = this.interaction;
    if (i?.type === "press" && i.dragging && i.id === m.id) return { ...m, ...i.at };
    const d = this.dropped.get(m.id);
    return d ? { ...m, ...d } : m;
  }

  private hit(client: Point): Marker | null {
    return hitTest(this.editable(), this.toCanvas(client), this.vp, HIT_RADIUS * this.ratio());
  }

  /** The box under the pointer in "draw-box" mode (it is moved, not drawn over). */
  private boxUnder(v: Point): number {
    return this.mode === "draw-box" ? boxAt(this.boxes, v) : -1;
  }

  private onDown(e: PointerEvent): void {
    if (e.button !== 0 || this.mode === "view") return;
    // preventDefault below also keeps the focus where it was; a press on the frame must leave
    // a form field (e.g. the kind select), or its keys would stay off the shortcuts.
    const active = (this.canvas as Partial<HTMLCanvasElement>).ownerDocument?.activeElement;
    if (active && active !== this.canvas && "blur" in active) (active as HTMLElement).blur();
    const client = { x: e.clientX, y: e.clientY };
    const v = this.toVideo(client);
    if (this.mode === "select") {
      const m = this.hit(client);
      if (m && m.id !== this.selected) this.emit("select", m.id);
      if (!m) {
        if (this.selected !== null) this.emit("select", null);
        return;
      }
      this.interaction = {
        type: "press",
        id: m.id,
        pointerId: e.pointerId,
        client,
        start: { marker: { x: m.x, y: m.y }, pointer: v },
        dragging: false,
        at: { x: m.x, y: m.y },
        locked: m.labelled,
      };
    } else if (this.mode === "add-query") {
      this.interaction = { type: "add", pointerId: e.pointerId, client };
    } else {
      if (!isInsideFrame(v, this.video)) return;
      const index = this.boxUnder(v);
      const under = this.boxes[index];
      this.interaction = under
        ? { type: "box-move", pointerId: e.pointerId, index, client, start: v, at: under, moved: false }
        : { type: "box", pointerId: e.pointerId, a: v, b: v };
    }
    this.capture(e.pointerId);
    // No text selection or native drag while a marker or a box follows the pointer.
    e.preventDefault();
  }

  private onMove(e: PointerEvent): void {
    const client = { x: e.clientX, y: e.clientY };
    const i = this.interaction;
    if (!i) {
      if (this.mode === "select") {
        // Labelled queries are locked: they can be selected, not dragged.
        const m = this.hit(client);
        this.setCursor(m ? (m.labelled ? "pointer" : "grab") : "default");
      } else if (this.mode === "draw-box") this.setCursor(this.boxUnder(this.toVideo(client)) >= 0 ? "move" : "crosshair");
      return;
    }
    if (e.pointerId !== i.pointerId) return;
    if (i.type === "press") {
      if (i.locked || (!i.dragging && !isDrag(i.client, client, DRAG_THRESHOLD))) return;
      i.dragging = true;
      i.at = dragTo(i.start, this.toVideo(client), this.video);
      this.setCursor("grabbing");
      this.paint();
    } else if (i.type === "box") {
      i.b = this.toVideo(client);
      this.paint();
    } else if (i.type === "box-move") {
      if (this.dragBox(i, client)) this.paint();
    }
  }

  /** Follow the pointer with a box being moved; false while under the drag threshold. */
  private dragBox(i: Extract<Interaction, { type: "box-move" }>, client: Point): boolean {
    if (!i.moved && !isDrag(i.client, client, DRAG_THRESHOLD)) return false;
    i.moved = true;
    const from = this.boxes[i.index];
    const v = this.toVideo(client);
    if (from) i.at = translateBox(from, v.x - i.start.x, v.y - i.start.y, this.video);
    return true;
  }

  private onUp(e: PointerEvent): void {
    const i = this.interaction;
    if (!i || e.pointerId !== i.pointerId) return;
    this.interaction = null;
    const client = { x: e.clientX, y: e.clientY };
    if (i.type === "press") {
      if (i.dragging) {
        const to = dragTo(i.start, this.toVideo(client), this.video);
        this.dropped.set(i.id, to);
        this.setCursor("grab");
        this.paint();
        this.emit("move", i.id, to);
      }
    } else if (i.type === "add") {
      const v = this.toVideo(client);
      if (this.frame !== null && isInsideFrame(v, this.video) && !isDrag(i.client, client, DRAG_THRESHOLD)) {
        this.emit("add", { frame: this.frame, x: v.x, y: v.y });
      }
    } else if (i.type === "box-move") {
      this.dragBox(i, client);
      this.paint();
      if (i.moved && this.frame !== null) this.emit("boxMove", i.index, i.at, this.frame);
    } else {
      const box = boxFromCorners(i.a, this.toVideo(client), this.video);
      this.paint();
      if (this.frame !== null && box.x1 - box.x0 >= 2 && box.y1 - box.y0 >= 2) this.emit("box", { ...box, kind: this.boxKind }, this.frame);
    }
  }

  private capture(pointerId: number): void {
    try {
      this.canvas.setPointerCapture(pointerId);
    } catch {
      // Synthetic events in tests have no active pointer to capture.
    }
  }

  private setCursor(cursor: string): void {
    // `style` is absent on the canvas stand-ins of unit tests.
    const style = (this.canvas as Partial<HTMLCanvasElement>).style;
    if (style) style.cursor = cursor;
  }

  private emit<K extends keyof AnnotationEvents>(event: K, ...args: Parameters<AnnotationEvents[K]>): void {
    for (const l of this.listeners[event]) (l as (...a: Parameters<AnnotationEvents[K]>) => void)(...args);
  }

  // ---- drawing ---------------------------------------------------------------------------

  private paint(): void {
    const { ctx, canvas } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const r = this.ratio();
    const d = canvas.dataset;
    d.frame = this.frame === null ? "" : String(this.frame);
    d.maskFrame = this.paintMask() ? String(this.frame) : "";
    const i = this.interaction;
    let boxes = this.boxes;
    if (i?.type === "box") boxes = [...boxes, { ...boxFromCorners(i.a, i.b, this.video), kind: this.boxKind }];
    else if (i?.type === "box-move") boxes = boxes.map((b, k) => (k === i.index ? i.at : b));
    drawBoxes(ctx, boxes, this.vp, r);
    d.boxes = String(this.boxes.length);
    let tracks = 0;
    if (this.tracksShown && this.frame !== null) {
      for (const track of this.tracks) {
        if (this.frame >= track.xs.length) continue;
        drawTrack(ctx, track, this.vp, { frame: this.frame, trail: 6, selected: false, dpr: r });
        tracks += 1;
      }
    }
    d.tracks = String(tracks);
    const { current, others } = splitByFrame(this.markers, this.frame);
    let shown = 0;
    if (this.layers.queries) {
      if (this.layers.otherFrames) {
        ctx.globalAlpha = 0.35;
        for (const m of others) drawMarker(ctx, m, this.vp, r * 0.75, false);
        ctx.globalAlpha = 1;
      }
      const list = this.editable();
      const sel = list.find((m) => m.id === this.selected);
      if (sel) drawBbox(ctx, sel, this.vp, r);
      for (const m of list) drawMarker(ctx, m, this.vp, r, m.id === this.selected);
      shown = list.length;
    }
    d.markers = String(shown);
    d.selected = this.selected !== null && current.some((m) => m.id === this.selected) ? String(this.selected) : "";
    this.decorate?.(ctx, this.vp, r);
  }

  /** Draws the mask of the frame on screen if it is decoded; starts loading it if not. */
  private paintMask(): boolean {
    const t = this.frame;
    if (!this.masks || !this.layers.masks || t === null || this.maskFailed.has(t)) return false;
    const bitmap = this.masks.get(t);
    if (!bitmap) {
      const cache = this.masks;
      cache.setCursor(t).then(
        () => {
          if (this.masks === cache && this.frame === t) this.paint();
        },
        (err: unknown) => {
          // A missing overlay is drawn as none; a stale (aborted) load may be asked for again.
          if (this.masks === cache && !isAbortError(err)) this.maskFailed.add(t);
        },
      );
      return false;
    }
    void this.masks.setCursor(t).catch(() => undefined);
    const rect = frameRect(this.video, this.vp);
    // Nearest-neighbour from 2× up keeps object edges on the pixel grid the sampler used.
    this.ctx.imageSmoothingEnabled = this.vp.scale < 2;
    try {
      this.ctx.drawImage(bitmap, 0, 0, bitmap.width, bitmap.height, rect.x, rect.y, rect.width, rect.height);
    } catch {
      return false;
    }
    return true;
  }
}
