/**
 * Opt-in timing probe for the player benchmark (e2e/bench/player.bench.ts): when the page finds
 * `window.__tracklabelPlayerPerf = { draws: [] }` (set by the benchmark before the app loads),
 * every frame the player draws is recorded with the time it was drawn and the first moment
 * after the browser painted it. Without the probe this does nothing.
 */

export interface DrawSample {
  frame: number;
  /** performance.now() when drawn on the canvas. */
  drawnAt: number;
  /** performance.now() after the paint of that frame (a message posted from rAF). */
  paintedAt: number;
}

interface Probe {
  draws: DrawSample[];
}

declare global {
  interface Window {
    __tracklabelPlayerPerf?: Probe;
  }
}

export function playerProbe(): { drawn: (frame: number) => void } | null {
  const target = typeof window === "undefined" ? undefined : window.__tracklabelPlayerPerf;
  if (!target) return null;
  return {
    drawn: (frame) => {
      const drawnAt = performance.now();
      requestAnimationFrame(() => {
        const channel = new MessageChannel();
        channel.port1.onmessage = () => {
          target.draws.push({ frame, drawnAt, paintedAt: performance.now() });
          channel.port1.close();
        };
        channel.port2.postMessage(0);
      });
    },
  };
}
