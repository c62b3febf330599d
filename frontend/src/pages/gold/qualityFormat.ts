/** Formatting of the gold quality page (pure, tested). */

/** A figure with its unit, or "—" when there is nothing to count. */
export function fmt(value: number | null, digits: number, unit = ""): string {
  return value === null || !Number.isFinite(value) ? "—" : `${value.toFixed(digits)}${unit}`;
}

/** Histogram bin labels from its edges (the last edge null = infinity): "0–0.5", …, "≥64". */
export function binLabels(edges: (number | null)[]): string[] {
  const out: string[] = [];
  for (let i = 0; i + 1 < edges.length; i++) {
    const lo = edges[i] ?? 0;
    const hi = edges[i + 1];
    out.push(hi === null || hi === undefined ? `≥${String(lo)}` : `${String(lo)}–${String(hi)}`);
  }
  return out;
}
