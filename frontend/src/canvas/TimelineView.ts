import { backingStoreSize } from "./geometry";

/**
 * A frame timeline on a canvas: rows of per-frame marks (visibility, phase-1 disagreement,
 * frames edited, frames not viewed yet, pixels moved between two revisions…), the cursor and
 * the query frame. Click or drag to seek. Rows are data: a colour per frame ("cells") or a
 * value in [0, 1] drawn as a bar ("bars"). Framework-free; labels live in the DOM beside it.
 */

export interface TimelineRow {
  id: string;
  label: string;
  /** CSS px. */
  height: number;
  kind: "cells" | "bars";
  /** cells: the colour of frame t, or null for nothing. */
  colour?: (t: number) => string | null;
  /** cells: stripe frame t's cell (drawn apart from a plain one, not by colour alone). */
  hatch?: (t: number) => boolean;
  /** bars: the bar height of frame t in [0, 1] (null: none) and its colour. */
  value?: (t: number) => number | null;
  barColour?: string;
}

export interface TimelineEvents {
  seek: (frame: number, phase: "start" | "move" | "end") => void;
}

export const ROW_GAP_CSS = 3;

export class TimelineView {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D | null;
  private readonly numFrames: number;
  private rows: TimelineRow[] = [];
  private cursor = 0;
  private queryFrame: number | null = null;
  private dragging: number | null = null;
  private readonly listeners = new Set<TimelineEvents["seek"]>();
  private readonly resizeObserver: ResizeObserver | null = null;
  private readonly offs: (() => void)[] = [];
  private raf = 0;
  /** The rows, drawn once per change of their data; a cursor move only composites. */
  private layer: HTMLCanvasElement | null = null;
  private layerDirty = true;

  constructor(canvas: HTMLCanvasElement, numFrames: number) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.numFrames = Math.max(1, numFrames);
    canvas.dataset.numFrames = String(numFrames);
    if (typeof ResizeObserver !== "undefined") {
      this.resizeObserver = new ResizeObserver(() => {
        this.paint();
      });
      this.resizeObserver.observe(canvas);
    }
    const listen = <K extends keyof HTMLElementEventMap>(type: K, fn: (e: HTMLElementEventMap[K]) => void) => {
      canvas.addEventListener(type, fn);
      this.offs.push(() => {
        canvas.removeEventListener(type, fn);
      });
    };
    listen("pointerdown", (e) => {
      if (e.button !== 0) return;
      this.dragging = e.pointerId;
      try {
        canvas.setPointerCapture(e.pointerId);
      } catch {
        // synthetic events in tests
      }
      this.emit(this.frameAt(e.clientX), "start");
    });
    listen("pointermove", (e) => {
      if (this.dragging === e.pointerId) this.emit(this.frameAt(e.clientX), "move");
    });
    const end = (e: PointerEvent) => {
      if (this.dragging !== e.pointerId) return;
      this.dragging = null;
      this.emit(this.frameAt(e.clientX), "end");
    };
    listen("pointerup", end);
    listen("pointercancel", end);
  }

  onSeek(listener: TimelineEvents["seek"]): () => void {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  }

  /** Total CSS height the rows need (the canvas box should be given it). */
  static heightOf(rows: readonly TimelineRow[]): number {
    return rows.reduce((h, r) => h + r.height + ROW_GAP_CSS, ROW_GAP_CSS);
  }

  setRows(rows: TimelineRow[]): void {
    this.rows = rows;
    this.layerDirty = true;
    this.schedule();
  }

  setCursor(t: number): void {
    if (t === this.cursor) return;
    this.cursor = t;
    this.canvas.dataset.cursor = String(t);
    this.schedule();
  }

  setQueryFrame(t: number | null): void {
    this.queryFrame = t;
    this.layerDirty = true;
    this.schedule();
  }

  /** Repaint (the rows' data changed). */
  redraw(): void {
    this.layerDirty = true;
    this.schedule();
  }

  /** The frame under client x. */
  frameAt(clientX: number): number {
    const rect = this.canvas.getBoundingClientRect();
    const f = rect.width > 0 ? Math.floor(((clientX - rect.left) / rect.width) * this.numFrames) : 0;
    return Math.min(this.numFrames - 1, Math.max(0, f));
  }

  dispose(): void {
    this.resizeObserver?.disconnect();
    for (const off of this.offs) off();
    if (this.raf) cancelAnimationFrame(this.raf);
    this.listeners.clear();
  }

  private emit(frame: number, phase: "start" | "move" | "end"): void {
    for (const l of this.listeners) l(frame, phase);
  }

  private schedule(): void {
    if (this.raf || typeof requestAnimationFrame === "undefined") {
      if (!this.raf) this.paint();
      return;
    }
    this.raf = requestAnimationFrame(() => {
      this.raf = 0;
      this.paint();
    });
  }

  private paint(): void {
    const ctx = this.ctx;
    if (!ctx) return;
    const rect = this.canvas.getBoundingClientRect();
    const dpr = typeof window === "undefined" ? 1 : window.devicePixelRatio;
    const store = backingStoreSize({ width: rect.width, height: rect.height }, dpr);
    if (this.canvas.width !== store.width || this.canvas.height !== store.height) {
      this.canvas.width = store.width;
      this.canvas.height = store.height;
      this.layerDirty = true;
    }
    const k = rect.height > 0 ? store.height / rect.height : dpr;
    const per = store.width / this.numFrames;
    if (this.layerDirty || !this.layer) this.paintRows(store.width, store.height, k);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    if (this.layer) ctx.drawImage(this.layer, 0, 0);
    const cx = (this.cursor + 0.5) * per;
    ctx.fillStyle = "rgba(0,0,0,0.7)";
    ctx.fillRect(cx - 2 * k, 0, 4 * k, store.height);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(cx - 1 * k, 0, 2 * k, store.height);
  }

  private paintRows(W: number, H: number, k: number): void {
    if (typeof document === "undefined") return;
    const layer = this.layer ?? document.createElement("canvas");
    this.layer = layer;
    layer.width = W;
    layer.height = H;
    const ctx = layer.getContext("2d");
    this.layerDirty = false;
    if (!ctx) return;
    const per = W / this.numFrames;
    ctx.fillStyle = "#171b21";
    ctx.fillRect(0, 0, W, H);
    let y = ROW_GAP_CSS * k;
    for (const row of this.rows) {
      const h = row.height * k;
      ctx.fillStyle = "#222831";
      ctx.fillRect(0, y, W, h);
      for (let t = 0; t < this.numFrames; t++) {
        const x0 = Math.floor(t * per);
        const x1 = Math.max(x0 + 1, Math.floor((t + 1) * per));
        if (row.kind === "cells") {
          const c = row.colour?.(t) ?? null;
          if (c === null) continue;
          ctx.fillStyle = c;
          ctx.fillRect(x0, y, x1 - x0, h);
          if (row.hatch?.(t)) hatchCell(ctx, x0, y, x1 - x0, h, k);
        } else {
          const v = row.value?.(t) ?? null;
          if (v === null || !(v > 0)) continue;
          const bh = Math.max(1, Math.min(1, v) * h);
          ctx.fillStyle = row.barColour ?? "#ff8a3d";
          ctx.fillRect(x0, y + h - bh, x1 - x0, bh);
        }
      }
      y += h + ROW_GAP_CSS * k;
    }
    if (this.queryFrame !== null) {
      const x = (this.queryFrame + 0.5) * per;
      ctx.fillStyle = "#ffd400";
      ctx.beginPath();
      ctx.moveTo(x - 5 * k, 0);
      ctx.lineTo(x + 5 * k, 0);
      ctx.lineTo(x, 7 * k);
      ctx.closePath();
      ctx.fill();
    }
  }
}

/** Dark diagonal stripes over one cell. */
function hatchCell(ctx: CanvasRenderingContext2D, x: number, y: number, w: number, h: number, k: number): void {
  const gap = 4 * k;
  ctx.save();
  ctx.beginPath();
  ctx.rect(x, y, w, h);
  ctx.clip();
  ctx.strokeStyle = "rgba(10,12,16,0.75)";
  ctx.lineWidth = 1.25 * k;
  ctx.beginPath();
  // Stripes on a grid fixed to the canvas (x + y = n·gap), so neighbouring cells join up.
  for (let s = Math.floor((x + y) / gap) * gap; s < x + w + y + h; s += gap) {
    ctx.moveTo(s - y, y);
    ctx.lineTo(s - y - h, y + h);
  }
  ctx.stroke();
  ctx.restore();
}
