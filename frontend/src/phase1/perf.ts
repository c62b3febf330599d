/**
 * Opt-in latency probe for the browser benchmark (e2e/bench): when the page finds
 * `window.__tracklabelPhase1Perf = { samples: [] }` (set by the benchmark before the app loads),
 * it records, for every answer that moves to the next frame, the time from the input event to
 * the first moment after the next pair was painted. Without the probe this does nothing.
 */

import { afterPaint } from "../canvas/afterPaint";

export interface PerfSample {
  kind: string;
  frame: number;
  /** Input event → after the paint of the next pair. */
  ms: number;
  /** Input event → the next frame drawn on the canvas (the page's own work). */
  drawnMs: number;
  /** Input event → start of the handler (the browser's input delivery). */
  handlerMs: number;
}

interface Probe {
  samples: PerfSample[];
}

declare global {
  interface Window {
    __tracklabelPhase1Perf?: Probe;
  }
}

let pending: { t0: number; kind: string; handler: number } | null = null;

function probe(): Probe | undefined {
  return typeof window === "undefined" ? undefined : window.__tracklabelPhase1Perf;
}

/** An answer input event (its timeStamp, same clock as performance.now()). */
export function markAnswer(timeStamp: number, kind: string): void {
  if (!probe()) return;
  pending = { t0: timeStamp, kind, handler: performance.now() };
}

/** The next frame is on the canvas: measure once the browser has painted it. */
export function framePainted(frame: number): void {
  const p = pending;
  const target = probe();
  if (!p || !target) return;
  pending = null;
  const drawn = performance.now();
  afterPaint(() => {
    target.samples.push({
      kind: p.kind,
      frame,
      ms: performance.now() - p.t0,
      drawnMs: drawn - p.t0,
      handlerMs: p.handler - p.t0,
    });
  });
}
