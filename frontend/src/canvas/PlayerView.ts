import { afterPaintLatest } from "./afterPaint";
import { DecoderPool } from "./decoderPool";
import { FrameCache, isAbortError, motionOrder, windowSplit, type FrameLoader, type Motion } from "./FrameCache";
import { clampFrameIndex, clickAnswer, fitState, frameRect, videoToCanvas, zoomedViewport, type Point, type Size } from "./geometry";
import { bindGestures, type GestureState } from "./gestures";
import { drawBBox, drawLoupe, loupePlacement } from "./marks";
import { playerProbe } from "./playerProbe";
import { provenanceName } from "../refine/provenance";
import { drawTrack, type DrawnTrack } from "./trackDraw";
import { ZoomView } from "./ZoomView";

/**
 * The refiner's player (and the review page's): one video frame at native resolution with
 * zoom, pan and a loupe, the tracks drawn over it, frames prefetched around the cursor in the
 * direction of motion and decoded off the main thread, and playback at the video's frame rate.
 * Framework-free; React reaches it through components/PlayerCanvas.tsx.
 *
 * Memory: decoded frames are ImageBitmaps of W×H×4 bytes. The cache holds at most
 * `capacity` of them (the window around the cursor, the frame on screen and a few spares):
 * with the default budget of 256 MiB that is 32 frames (253 MiB) at 1080p and 72 at 720p,
 * whatever the video's length. Beside each, when fit zoom shows the video at most
 * FITTED_MAX_SCALE of its size, a copy at the drawn size (PlayerFrame): at most
 * FITTED_MAX_SCALE² = 36 % more, so the bound is 1.36 × the budget (348 MiB; a unit test
 * checks it).
 *
 * Drawing a frame downscaled makes the page filter all its pixels (≈ 4–5 ms a frame at 720p
 * and 1080p on the bench machine), between the key and the paint; drawing a copy already at
 * the drawn size is a ~1:1 blit (≈ 1 ms). Frames are loaded full-size first (what a held key
 * or playback needs, as fast as the decoder goes); the copies are made in the worker while
 * the player is idle — no load running, no frame asked for in the last IDLE_MS, not playing —
 * nearest the cursor first, and a frame is drawn from its copy once it has one. A frame shown
 * for a moment only (asked for within IDLE_MS of the one before: a held key; playback) that has
 * no copy yet is filtered bilinearly (≈ 1 ms at 1080p instead of ≈ 8 ms with mipmaps) and drawn
 * again at full quality once the player is idle for IDLE_MS.
 *
 * The canvas tells tests and tools what it shows: `data-frame` (drawn), `data-wanted`,
 * `data-playing`, `data-point-x/-y/-visible` (the selected track at the drawn frame),
 * `data-cached` (frames decoded), `data-play-shown` / `data-play-late` (frames shown by the
 * current or last playback, and how many of them after their time), and ZoomView's viewport
 * attributes.
 */

export type PlayerMode = "edit" | "view";
export type LoupeMode = "pointer" | "point";

export interface PlayerQuery {
  frame: number;
  x: number;
  y: number;
  bbox: readonly number[] | null;
}

export interface PlayerViewOptions {
  video: Size & { numFrames: number; fps: number };
  frameUrl?: (t: number) => string;
  load?: FrameLoader<ImageBitmap>;
  /** Bytes of decoded frames to keep (default 256 MiB). */
  budgetBytes?: number;
  query?: PlayerQuery | null;
  /** Frames on each side of the current one in a track's trail. */
  trail?: number;
  /** The decoding workers to load `frameUrl` with (default: a pool of decoderWorkers()). */
  decoders?: DecoderPool;
}

export interface PlayerEvents {
  /** Frame `index` is on the canvas. */
  drawn: (index: number) => void;
  loading: (loading: boolean) => void;
  error: (index: number, error: unknown) => void;
  /** A click on the frame shown, at video point `point` (exact, sub-pixel). */
  place: (frame: number, point: Point) => void;
  zoom: (zoom: number) => void;
  playing: (playing: boolean) => void;
}

type Listeners = { [K in keyof PlayerEvents]: Set<PlayerEvents[K]> };

export const DEFAULT_BUDGET_BYTES = 256 * 1024 * 1024;
/** Fit zoom at most this scale: frames also get a copy at the drawn size. */
export const FITTED_MAX_SCALE = 0.6;
/** No frame asked for in this long (two key repeats): the player is idle. */
const IDLE_MS = 70;

/** A cached frame: full resolution, and once the worker made it, a copy at the fit size. */
export interface PlayerFrame {
  full: ImageBitmap;
  fitted: ImageBitmap | null;
}

function closeFrame(frame: PlayerFrame): void {
  frame.full.close();
  frame.fitted?.close();
  frame.fitted = null;
}

type FitSize = { width: number; height: number } | null;
const SPARE_FRAMES = 2;
const LOUPE_DIAMETER_CSS = 170;
const LOUPE_MIN_PIXEL_CSS = 12;

/**
 * Decoding workers: one core is left to the page and the compositor (on two cores a second
 * decoder made every step wait for a core while prefetching), at most two.
 */
export function decoderWorkers(cores = typeof navigator === "undefined" ? 2 : navigator.hardwareConcurrency || 2): number {
  return Math.max(1, Math.min(2, cores - 1));
}

export function framesForBudget(video: Size, budgetBytes: number): number {
  const per = Math.max(1, video.width * video.height * 4);
  // The window, plus the cursor's frame, the frame on screen and the spares (FrameCache.capacity).
  return Math.max(4, Math.floor(budgetBytes / per) - SPARE_FRAMES - 2);
}

/** The size frames are drawn at fit zoom on a `store`-sized canvas, when worth a copy. */
export function fittedSize(video: Size, store: Size): FitSize {
  const vp = zoomedViewport(video, store, fitState(video));
  if (!(vp.scale > 0) || vp.scale > FITTED_MAX_SCALE) return null;
  const r = frameRect(video, vp);
  const size = { width: Math.round(r.width), height: Math.round(r.height) };
  return size.width >= 1 && size.height >= 1 ? size : null;
}

/**
 * The frame to scale next: the first of the prefetch order (the cursor, the next step stops
 * ahead, the frames ahead, those behind: FrameCache.motionOrder) that `needs` one.
 */
export function nextToFit(cursor: number, motion: Motion, window: number, numFrames: number, needs: (index: number) => boolean): number | null {
  const { ahead, behind } = windowSplit(window, motion);
  for (const i of motionOrder(cursor, motion, ahead, behind, numFrames)) if (needs(i)) return i;
  return null;
}

export class PlayerView {
  readonly video: Size & { numFrames: number; fps: number };
  private readonly view: ZoomView;
  private readonly overlay: HTMLCanvasElement;
  private readonly octx: CanvasRenderingContext2D | null;
  private readonly cache: FrameCache<PlayerFrame>;
  private readonly pool: DecoderPool | null;
  private readonly query: PlayerQuery | null;
  private readonly trail: number;
  private modeValue: PlayerMode = "edit";
  private tracks: DrawnTrack[] = [];
  private selected: number | null = null;
  private showTracks = true;
  private wanted = 0;
  private waiting = false;
  private motion: Motion = { direction: 1, step: 1, playing: false };
  private loupeMode: LoupeMode = "pointer";
  private loupeOn = true;
  private pointer: Point | null = null;
  private gestures: GestureState = { panning: false };
  private overlayFrame = 0;
  private readonly cursorAfterPaint = afterPaintLatest((index: number) => {
    if (this.disposed || this.wanted !== index) return; // a later show() moved it already
    void this.cache.setCursor(index).catch(() => undefined);
  });
  private overlayDrawn = true;
  private fit: FitSize = null;
  private readonly windowFrames: number;
  private lastAsked = -Infinity;
  private upgradeTimer: ReturnType<typeof setTimeout> | null = null;
  private settleTimer: ReturnType<typeof setTimeout> | null = null;
  private upgrading: AbortController | null = null;
  private play: { start: number; startFrame: number; direction: 1 | -1; raf: number; k: number } | null = null;
  private playStats = { shown: 0, late: 0 };
  private disposed = false;
  private readonly listeners: Listeners = {
    drawn: new Set(),
    loading: new Set(),
    error: new Set(),
    place: new Set(),
    zoom: new Set(),
    playing: new Set(),
  };
  private readonly offs: (() => void)[] = [];

  constructor(elements: { main: HTMLCanvasElement; overlay: HTMLCanvasElement }, options: PlayerViewOptions) {
    this.video = options.video;
    this.query = options.query ?? null;
    this.trail = options.trail ?? 8;
    const size = { width: options.video.width, height: options.video.height };
    this.overlay = elements.overlay;
    this.octx = elements.overlay.getContext("2d");
    // The resize callback also runs inside the ZoomView constructor, before `view` is set.
    let ready = false;
    this.view = new ZoomView(elements.main, size, {
      onResize: () => {
        if (!ready) return;
        this.fit = fittedSize(size, this.view.store);
        this.scheduleUpgrade();
        this.syncOverlay();
      },
    });
    ready = true;
    this.view.decorate = (ctx, vp, dpr) => {
      const shown = this.view.frameIndex;
      if (shown === null) return;
      const q = this.query;
      if (q?.bbox && shown === q.frame) drawBBox(ctx, q.bbox, vp, dpr);
      if (!this.showTracks) return;
      for (const track of this.tracks) {
        if (track.id === this.selected) continue;
        drawTrack(ctx, track, vp, { frame: shown, trail: Math.min(3, this.trail), selected: false, dpr });
      }
      const sel = this.selectedTrack();
      if (sel) drawTrack(ctx, sel, vp, { frame: shown, trail: this.trail, selected: true, dpr });
    };
    let plain = options.load;
    if (!plain) {
      if (!options.frameUrl) throw new Error("PlayerView needs `load` or `frameUrl`");
      this.pool = options.decoders ?? new DecoderPool(options.frameUrl, decoderWorkers());
      plain = this.pool.load;
    } else {
      this.pool = null;
    }
    this.fit = fittedSize(size, this.view.store);
    const base = plain;
    const load: FrameLoader<PlayerFrame> = (t, signal) => {
      const done = base(t, signal).then((full) => ({ full, fitted: null }));
      void done.finally(() => {
        this.scheduleUpgrade();
      }).catch(() => undefined);
      return done;
    };
    const frames = framesForBudget(size, options.budgetBytes ?? DEFAULT_BUDGET_BYTES);
    this.windowFrames = frames;
    this.cache = new FrameCache<PlayerFrame>({
      numFrames: options.video.numFrames,
      load,
      release: closeFrame,
      window: frames,
      spare: SPARE_FRAMES,
      maxConcurrent: 4,
      stored: (index) => {
        this.arrived(index);
      },
    });
    if (this.pool) {
      this.pool.onLate = (index, full) => {
        // A frame the cursor passed while it decoded (a held key): kept if in the window.
        if (!this.disposed) this.cache.offer(index, { full, fitted: null });
        else full.close();
      };
    }
    this.view.canvas.dataset.capacity = String(this.cache.capacity);
    this.syncOverlay();
    const g = bindGestures(elements.main, {
      click: (at) => {
        this.placeAt(at);
      },
      canPan: () => this.view.zoomState.zoom > 1,
      pan: (dx, dy) => {
        this.view.panClient(dx, dy);
        this.zoomChanged();
      },
      panEnd: () => {
        this.scheduleOverlay();
      },
      zoom: (at, factor) => {
        this.view.zoomAtClient(at, factor);
        this.zoomChanged();
      },
      hover: (at) => {
        this.pointer = at;
        this.scheduleOverlay();
      },
    });
    this.gestures = g.state;
    this.offs.push(g.off);
  }

  on<K extends keyof PlayerEvents>(event: K, listener: PlayerEvents[K]): () => void {
    this.listeners[event].add(listener);
    return () => {
      this.listeners[event].delete(listener);
    };
  }

  get mode(): PlayerMode {
    return this.modeValue;
  }

  setMode(mode: PlayerMode): void {
    this.modeValue = mode;
    this.view.canvas.dataset.mode = mode;
    this.drawOverlay();
  }

  /** Frame on the canvas (null before the first one arrives). */
  get shownFrame(): number | null {
    return this.view.frameIndex;
  }

  get wantedFrame(): number {
    return this.wanted;
  }

  get zoom(): number {
    return this.view.zoomState.zoom;
  }

  get isPlaying(): boolean {
    return this.play !== null;
  }

  /** Decoded frames held now, at most, and the bytes that bound means. */
  get memory(): { cached: number; capacity: number; boundBytes: number } {
    return {
      cached: this.cache.cachedIndices.length,
      capacity: this.cache.capacity,
      boundBytes: this.cache.capacity * this.video.width * this.video.height * 4,
    };
  }

  /** Playback so far: frames shown, and how many came later than their time. */
  get playbackStats(): { shown: number; late: number } {
    return { ...this.playStats };
  }

  /**
   * Show frame t. A decoded frame is painted at once, in the same task as the key press;
   * otherwise the previous frame stays up (clicks are ignored) until t arrives. `motion` says
   * how the cursor moves, so prefetching looks that way.
   */
  show(t: number, motion?: Partial<Motion>): void {
    const index = clampFrameIndex(t, this.video.numFrames);
    const now = performance.now();
    // Asked for again within IDLE_MS (a held key): a frame on screen for a moment (see paint).
    const moving = now - this.lastAsked < IDLE_MS;
    this.lastAsked = now;
    this.scheduleUpgrade(IDLE_MS);
    this.scheduleSettle(IDLE_MS);
    // A held key: the frames passed are not waited for (FrameCache: Motion.held).
    this.motion = { ...this.motion, ...motion, held: moving };
    this.cache.setMotion(this.motion);
    this.wanted = index;
    this.view.canvas.dataset.wanted = String(index);
    const cached = this.cache.get(index);
    if (cached) {
      this.paint(cached, index, moving);
      // Moving the window (aborts, new fetches, evictions) waits until the frame is on screen.
      this.cursorAfterPaint(index);
      return;
    }
    this.setWaiting(true);
    this.cache.setCursor(index).then(
      (frame) => {
        // A frame waited for (a jump, or a key faster than the decoder) is drawn at once with the
        // fast filter: its first full-quality draw would build the mipmaps of a new 1080p bitmap
        // (tens of ms) between the click and the picture; settle() draws it at full quality
        // IDLE_MS later.
        if (this.wanted !== index || this.disposed) return;
        this.paint(frame, index, true);
        // Prefetching around it starts once it is on screen (FrameCache: a jump loads alone).
        this.cursorAfterPaint(index);
      },
      (err: unknown) => {
        if (isAbortError(err) || this.wanted !== index || this.disposed) return;
        this.setWaiting(false);
        for (const l of this.listeners.error) l(index, err);
      },
    );
  }

  /** The tracks to draw (their arrays are read at every paint: call redraw() after changes). */
  setTracks(tracks: DrawnTrack[], selected: number | null): void {
    this.tracks = tracks;
    this.selected = selected;
    this.redraw();
  }

  setTracksVisible(visible: boolean): void {
    this.showTracks = visible;
    this.redraw();
  }

  redraw(): void {
    this.view.redraw();
    this.updatePointData();
    this.drawOverlay();
  }

  zoomBy(factor: number): void {
    const p = this.selectedPoint();
    if (p && factor > 1) this.view.zoomOn(this.zoom * factor, p);
    else this.view.zoomAtCentre(factor);
    this.zoomChanged();
  }

  resetZoom(): void {
    this.view.resetZoom();
    this.zoomChanged();
  }

  /** Keep the selected point on screen (after a nudge while zoomed in). */
  followPoint(): void {
    const p = this.selectedPoint();
    if (!p || this.zoom <= 1) return;
    const c = videoToCanvas(p, this.view.viewport);
    const margin = 0.12;
    const { width, height } = this.view.store;
    if (c.x < width * margin || c.x > width * (1 - margin) || c.y < height * margin || c.y > height * (1 - margin)) {
      this.view.zoomOn(this.zoom, p);
      this.zoomChanged();
    }
  }

  /** The loupe follows the pointer, or sits on the selected point (Z). */
  setLoupe(mode: LoupeMode, on = true): void {
    this.loupeMode = mode;
    this.loupeOn = on;
    this.view.canvas.dataset.loupe = on ? mode : "off";
    this.drawOverlay();
  }

  get loupe(): { mode: LoupeMode; on: boolean } {
    return { mode: this.loupeMode, on: this.loupeOn };
  }

  /** Play from the current frame at the video's frame rate (never skipping a frame). */
  startPlayback(direction: 1 | -1 = 1): void {
    if (this.play) return;
    const from = this.wanted;
    if ((direction > 0 && from >= this.video.numFrames - 1) || (direction < 0 && from <= 0)) return;
    this.motion = { direction, step: 1, playing: true };
    this.cache.setMotion(this.motion);
    void this.cache.setCursor(from).catch(() => undefined);
    this.playStats = { shown: 0, late: 0 };
    this.view.canvas.dataset.playShown = "0";
    this.view.canvas.dataset.playLate = "0";
    this.play = { start: performance.now(), startFrame: from, direction, raf: 0, k: 0 };
    this.view.canvas.dataset.playing = "true";
    for (const l of this.listeners.playing) l(true);
    this.play.raf = requestAnimationFrame((now) => {
      this.tick(now);
    });
  }

  stopPlayback(): void {
    const p = this.play;
    if (!p) return;
    cancelAnimationFrame(p.raf);
    this.play = null;
    this.scheduleSettle(IDLE_MS);
    this.motion = { ...this.motion, playing: false };
    this.cache.setMotion(this.motion);
    this.view.canvas.dataset.playing = "false";
    for (const l of this.listeners.playing) l(false);
  }

  resize(): void {
    this.view.resize();
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.stopPlayback();
    for (const off of this.offs) off();
    if (this.overlayFrame) cancelAnimationFrame(this.overlayFrame);
    if (this.upgradeTimer !== null) clearTimeout(this.upgradeTimer);
    if (this.settleTimer !== null) clearTimeout(this.settleTimer);
    this.upgrading?.abort();
    this.cache.dispose();
    this.pool?.dispose();
    this.view.dispose();
    for (const set of Object.values(this.listeners) as Set<unknown>[]) set.clear();
  }

  private tick(now: number): void {
    const p = this.play;
    if (!p || this.disposed) return;
    const period = 1000 / Math.max(1, this.video.fps);
    const next = p.startFrame + p.direction * (p.k + 1);
    if (next < 0 || next >= this.video.numFrames) {
      this.stopPlayback();
      return;
    }
    const due = p.start + (p.k + 1) * period;
    if (now + 2 >= due) {
      const frame = this.cache.get(next);
      if (frame) {
        p.k += 1;
        this.wanted = next;
        this.view.canvas.dataset.wanted = String(next);
        this.paint(frame, next, true);
        void this.cache.setCursor(next).catch(() => undefined);
        this.playStats.shown += 1;
        if (now > due + period) {
          // Late (the frame was not decoded in time): count it and keep time from here, so one
          // stall does not make every later frame late too.
          this.playStats.late += 1;
          p.start = now - p.k * period;
        }
        this.view.canvas.dataset.playShown = String(this.playStats.shown);
        this.view.canvas.dataset.playLate = String(this.playStats.late);
      } else if (!this.cache.isLoading(next)) {
        void this.cache.setCursor(next).catch(() => undefined);
      }
    }
    p.raf = requestAnimationFrame((t) => {
      this.tick(t);
    });
  }

  private scheduleSettle(delay: number): void {
    if (this.disposed || this.settleTimer !== null) return;
    this.settleTimer = setTimeout(() => {
      this.settleTimer = null;
      this.settle();
    }, delay);
  }

  /**
   * A frame arrived while the player waits for a later one (a held key outran the decoder):
   * one on the way from the frame on screen to the one asked for is shown meanwhile, so the
   * picture keeps moving and a slow decoder skips frames rather than freezing it.
   */
  private arrived(index: number): void {
    if (this.disposed || this.play || !this.waiting || !this.motion.held) return;
    const shown = this.view.frameIndex;
    const d = this.motion.direction;
    if (shown === null || (index - shown) * d <= 0 || (this.wanted - index) * d <= 0) return;
    const frame = this.cache.peek(index);
    if (frame) this.paint(frame, index, true, true);
  }

  /**
   * Idle again (no frame asked for in IDLE_MS): frames behind the cursor are prefetched again,
   * and the frame on screen, if drawn with the fast filter, is drawn at full quality.
   */
  private settle(): void {
    if (this.disposed || this.play) return;
    const since = performance.now() - this.lastAsked;
    if (since < IDLE_MS) {
      this.scheduleSettle(IDLE_MS - since);
      return;
    }
    if (this.motion.held) {
      this.motion = { ...this.motion, held: false };
      this.cache.setMotion(this.motion);
      void this.cache.setCursor(this.wanted).catch(() => undefined);
    }
    if (!this.view.drawnFast) return;
    const index = this.view.frameIndex;
    const frame = index === null ? undefined : this.cache.peek(index);
    if (index !== null && frame) this.paint(frame, index);
  }

  /** Look for a frame to give its fit-size copy once the player is idle (see the top). */
  private scheduleUpgrade(delay = 0): void {
    if (this.disposed || !this.pool?.fitted || this.upgradeTimer !== null) return;
    this.upgradeTimer = setTimeout(() => {
      this.upgradeTimer = null;
      this.upgrade();
    }, delay);
  }

  private upgrade(): void {
    const fitted = this.pool?.fitted;
    const fit = this.fit;
    if (this.disposed || !fitted || !fit || this.upgrading || this.play) return;
    const since = performance.now() - this.lastAsked;
    if (since < IDLE_MS) {
      this.scheduleUpgrade(IDLE_MS - since);
      return;
    }
    if (this.cache.loadingIndices.length > 0) return; // each load settling looks again
    const next = nextToFit(this.wanted, this.motion, this.windowFrames, this.video.numFrames, (i) => {
      const f = this.cache.peek(i);
      return f !== undefined && !(f.fitted !== null && f.fitted.width === fit.width && f.fitted.height === fit.height);
    });
    if (next === null) return;
    const controller = new AbortController();
    this.upgrading = controller;
    fitted(next, fit, controller.signal).then(
      (bitmap) => {
        const frame = this.cache.peek(next);
        const current = this.fit;
        if (!this.disposed && frame && current && bitmap.width === current.width && bitmap.height === current.height) {
          frame.fitted?.close();
          frame.fitted = bitmap;
        } else {
          bitmap.close();
        }
      },
      () => undefined,
    ).finally(() => {
      if (this.upgrading === controller) this.upgrading = null;
      this.scheduleUpgrade();
    });
  }

  private selectedTrack(): DrawnTrack | undefined {
    return this.tracks.find((t) => t.id === this.selected);
  }

  private selectedPoint(): Point | null {
    const sel = this.selectedTrack();
    const t = this.view.frameIndex ?? this.wanted;
    if (!sel) return null;
    const x = sel.xs[t];
    const y = sel.ys[t];
    return x === undefined || y === undefined ? null : { x, y };
  }

  /**
   * Draw a frame; `fast` while it is on screen for a moment only (held keys, playback): a full
   * frame is then filtered cheaply (ZoomView.draw), and drawn again at full quality once the
   * player has been idle for IDLE_MS (settle).
   */
  private paint(frame: PlayerFrame, index: number, fast = false, onTheWay = false): void {
    this.cache.pin(index);
    this.view.draw(frame.full, index, frame.fitted, fast);
    if (this.view.drawnFast) this.scheduleSettle(IDLE_MS);
    this.view.canvas.dataset.cached = String(this.cache.cachedIndices.length);
    if (!onTheWay) this.setWaiting(false);
    this.updatePointData();
    this.drawOverlay();
    playerProbe()?.drawn(index, this.view.canvas);
    for (const l of this.listeners.drawn) l(index);
  }

  private updatePointData(): void {
    const d = this.view.canvas.dataset;
    const sel = this.selectedTrack();
    const t = this.view.frameIndex;
    if (!sel || t === null) {
      delete d.pointX;
      delete d.pointY;
      delete d.pointVisible;
      delete d.pointProvenance;
      return;
    }
    d.pointX = String(sel.xs[t]);
    d.pointY = String(sel.ys[t]);
    d.pointVisible = String(sel.vis[t] === 1);
    d.pointProvenance = provenanceName(sel.provenance?.[t]);
  }

  private setWaiting(waiting: boolean): void {
    if (this.waiting === waiting) return;
    this.waiting = waiting;
    this.view.canvas.dataset.loading = String(waiting);
    for (const l of this.listeners.loading) l(waiting);
  }

  private zoomChanged(): void {
    this.drawOverlay();
    for (const l of this.listeners.zoom) l(this.zoom);
  }

  private placeAt(client: Point): void {
    if (this.modeValue !== "edit" || this.view.frameIndex !== this.wanted || this.play) return;
    const p = clickAnswer(this.view.clientToVideo(client), this.video);
    if (!p) return;
    for (const l of this.listeners.place) l(this.wanted, p);
  }

  private syncOverlay(): void {
    const c = this.view.canvas;
    if (this.overlay.width !== c.width || this.overlay.height !== c.height) {
      this.overlay.width = c.width;
      this.overlay.height = c.height;
    }
    this.drawOverlay();
  }

  private scheduleOverlay(): void {
    if (this.overlayFrame) return;
    this.overlayFrame = requestAnimationFrame(() => {
      this.overlayFrame = 0;
      this.drawOverlay();
    });
  }

  private drawOverlay(): void {
    const ctx = this.octx;
    if (!ctx || this.disposed) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    // Clearing a clear canvas still makes the browser composite it again: only when drawn on.
    if (this.overlayDrawn) ctx.clearRect(0, 0, this.overlay.width, this.overlay.height);
    this.overlayDrawn = false;
    const bitmap = this.view.currentBitmap;
    if (!this.loupeOn || !bitmap || this.gestures.panning || this.play) return;
    const dpr = this.view.dpr;
    const vp = this.view.viewport;
    const diameter = LOUPE_DIAMETER_CSS * dpr;
    const point = this.selectedPoint();
    let at: Point;
    let centre: Point;
    if (this.loupeMode === "point") {
      if (!point) return;
      at = point;
      // In the corner away from the point, so it never hides what it magnifies.
      const c = videoToCanvas(point, vp);
      const { width, height } = this.view.store;
      const m = 12 * dpr + diameter / 2;
      centre = { x: c.x < width / 2 ? width - m : m, y: c.y < height / 2 ? height - m : m };
    } else {
      if (!this.pointer || this.modeValue !== "edit") return;
      at = this.view.clientToVideo(this.pointer);
      if (at.x < 0 || at.y < 0 || at.x >= this.video.width || at.y >= this.video.height) return;
      centre = loupePlacement(this.view.clientToCanvas(this.pointer), diameter, this.view.store, 28 * dpr);
    }
    const sel = this.selectedTrack();
    const t = this.view.frameIndex;
    const visible = sel && t !== null && sel.vis[t] === 1;
    drawLoupe(ctx, {
      bitmap,
      video: this.video,
      at,
      centre,
      diameter,
      viewScale: vp.scale,
      loupeScale: Math.max(vp.scale * 3, LOUPE_MIN_PIXEL_CSS * dpr),
      dpr,
      answer: visible ? point : null,
    });
    this.overlayDrawn = true;
  }
}
