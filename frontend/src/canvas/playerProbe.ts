/**
 * Opt-in timing probe for the player benchmark (e2e/bench/player.bench.ts): when the page finds
 * `window.__tracklabelPlayerPerf = { draws: [] }` (set by the benchmark before the app loads),
 * every frame the player draws is recorded with the time it was drawn and the first moment
 * after the browser painted it. With `read` set, the probe also asks it what the canvas shows
 * right after the draw (the benchmark decodes the frame stamp from the pixels), so every frame
 * painted is checked. Without the probe this does nothing.
 */

import { afterPaint } from "./afterPaint";

export interface DrawSample {
  frame: number;
  /** performance.now() when drawn on the canvas. */
  drawnAt: number;
  /** performance.now() after the paint of that frame (a message posted from rAF). */
  paintedAt: number;
  /** What `read` found on the canvas just after the draw (null: nothing readable). */
  seen?: number | null;
}

interface Probe {
  draws: DrawSample[];
  read?: (canvas: HTMLCanvasElement) => number | null;
}

declare global {
  interface Window {
    __tracklabelPlayerPerf?: Probe;
  }
}

export function playerProbe(): { drawn: (frame: number, canvas: HTMLCanvasElement) => void } | null {
  const target = typeof window === "undefined" ? undefined : window.__tracklabelPlayerPerf;
  if (!target) return null;
  return {
    drawn: (frame, canvas) => {
      const drawnAt = performance.now();
      const seen = target.read ? target.read(canvas) : undefined;
      afterPaint(() => {
        target.draws.push({ frame, drawnAt, paintedAt: performance.now(), seen });
      });
    },
  };
}
