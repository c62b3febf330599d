import { wheelZoomFactor, type Point } from "./geometry";

/**
 * Pointer gestures on a zoomable frame canvas, shared by the phase-1 pair and the refiner's
 * player: a click (press and release without moving) places, a drag pans once zoomed in, the
 * wheel zooms at the pointer, and hover positions feed the loupe.
 */

export interface GestureHandlers {
  /** A click at client point `at` (where the press was). */
  click: (at: Point, timeStamp: number) => void;
  /** Drag by (dx, dy) client px; only called while `canPan()` said yes at the start of the drag. */
  pan: (dx: number, dy: number) => void;
  canPan: () => boolean;
  /** The wheel turned over `at` by `factor`. */
  zoom: (at: Point, factor: number) => void;
  /** The pointer moved over the canvas (null: it left). */
  hover?: (at: Point | null) => void;
  /** A drag ended. */
  panEnd?: () => void;
}

export const DRAG_THRESHOLD_PX = 4;

export interface GestureState {
  readonly panning: boolean;
}

/** Listen on `el`; returns the state (panning or not) and a function removing the listeners. */
export function bindGestures(el: HTMLElement, h: GestureHandlers): { state: GestureState; off: () => void } {
  let drag: { id: number; x: number; y: number; lastX: number; lastY: number; panning: boolean } | null = null;
  const state = {
    get panning() {
      return drag?.panning ?? false;
    },
  };
  const offs: (() => void)[] = [];
  const listen = <K extends keyof HTMLElementEventMap>(
    type: K,
    fn: (e: HTMLElementEventMap[K]) => void,
    opts?: AddEventListenerOptions,
  ) => {
    el.addEventListener(type, fn, opts);
    offs.push(() => {
      el.removeEventListener(type, fn, opts);
    });
  };
  listen(
    "wheel",
    (e) => {
      e.preventDefault();
      h.zoom({ x: e.clientX, y: e.clientY }, wheelZoomFactor(e.deltaY, e.deltaMode));
    },
    { passive: false },
  );
  listen("pointerdown", (e) => {
    if (e.button !== 0) return;
    drag = { id: e.pointerId, x: e.clientX, y: e.clientY, lastX: e.clientX, lastY: e.clientY, panning: false };
    try {
      el.setPointerCapture(e.pointerId);
    } catch {
      // synthetic events in tests have no active pointer
    }
  });
  listen("pointermove", (e) => {
    const d = drag;
    if (d?.id === e.pointerId) {
      if (!d.panning && Math.hypot(e.clientX - d.x, e.clientY - d.y) > DRAG_THRESHOLD_PX && h.canPan()) {
        d.panning = true;
      }
      if (d.panning) {
        h.pan(e.clientX - d.lastX, e.clientY - d.lastY);
        d.lastX = e.clientX;
        d.lastY = e.clientY;
      }
    }
    h.hover?.({ x: e.clientX, y: e.clientY });
  });
  listen("pointerup", (e) => {
    const d = drag;
    drag = null;
    if (d?.id !== e.pointerId || d.panning) {
      if (d?.panning) h.panEnd?.();
      return;
    }
    if (Math.hypot(e.clientX - d.x, e.clientY - d.y) > DRAG_THRESHOLD_PX) return;
    h.click({ x: d.x, y: d.y }, e.timeStamp);
  });
  listen("pointercancel", () => {
    drag = null;
  });
  listen("pointerleave", () => {
    h.hover?.(null);
  });
  return {
    state,
    off: () => {
      for (const off of offs) off();
    },
  };
}
