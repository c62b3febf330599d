/** Wording of campaign settings and figures. */

export function segmentLabel(length: number): string {
  return length === 0 ? "whole track" : `${String(length)} frames`;
}

export function formatDuration(seconds: number): string {
  if (!Number.isFinite(seconds) || seconds <= 0) return "0 s";
  if (seconds < 60) return `${String(Math.round(seconds))} s`;
  const m = Math.floor(seconds / 60);
  const s = Math.round(seconds % 60);
  if (m < 60) return s ? `${String(m)} min ${String(s)} s` : `${String(m)} min`;
  return `${String(Math.floor(m / 60))} h ${String(m % 60)} min`;
}
