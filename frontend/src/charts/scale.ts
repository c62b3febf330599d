/**
 * Chart maths, pure and framework-free: the SVG components only place what these return.
 * Values map to SVG user units (y grows downward, so a value axis runs from the bottom up).
 */

export interface LinearScale {
  (value: number): number;
  domain: readonly [number, number];
  range: readonly [number, number];
  invert(position: number): number;
}

/** Maps [d0, d1] onto [r0, r1] linearly; a zero-width domain maps everything to r0. */
export function linearScale(domain: readonly [number, number], range: readonly [number, number]): LinearScale {
  const [d0, d1] = domain;
  const [r0, r1] = range;
  const span = d1 - d0;
  const scale = ((v: number) => (span === 0 ? r0 : r0 + ((v - d0) / span) * (r1 - r0))) as LinearScale;
  scale.domain = domain;
  scale.range = range;
  scale.invert = (p: number) => (r1 === r0 ? d0 : d0 + ((p - r0) / (r1 - r0)) * span);
  return scale;
}

/** The "nice" step (1, 2 or 5 × 10^k) that splits `span` into about `count` intervals. */
export function niceStep(span: number, count: number): number {
  if (!(span > 0) || !Number.isFinite(span) || count < 1) return 1;
  const raw = span / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  const fraction = raw / power;
  const nice = fraction <= 1 ? 1 : fraction <= 2 ? 2 : fraction <= 5 ? 5 : 10;
  return nice * power;
}

/**
 * Ticks from 0 to a nice ceiling at or above `max` (bars start at zero): e.g. max 33.3 →
 * [0, 10, 20, 30, 40]. Steps are never smaller than `minStep`. `max` ≤ 0 or not finite gives [0, 1] so an all-zero chart still has an axis.
 */
export function zeroBasedTicks(max: number, count = 4, minStep = 0): number[] {
  if (!(max > 0) || !Number.isFinite(max)) return [0, 1];
  // minStep = 1 for counts: no tick at 0.5 tracks.
  const step = Math.max(niceStep(max, count), minStep);
  const top = Math.ceil(max / step - 1e-9) * step;
  const ticks: number[] = [];
  // Index-based, so repeated float addition cannot drift (0.1 + 0.2 …).
  for (let i = 0; i * step <= top + step * 1e-9; i++) ticks.push(roundTo(i * step, step));
  return ticks;
}

function roundTo(value: number, step: number): number {
  const decimals = Math.max(0, -Math.floor(Math.log10(step)));
  return Number(value.toFixed(decimals));
}

export interface Band {
  /** Left edge of band i. */
  x(i: number): number;
  /** Centre of band i. */
  centre(i: number): number;
  bandwidth: number;
  step: number;
}

/**
 * `n` equal bands over [r0, r1] with `paddingInner` (share of a step between bands) and
 * `paddingOuter` (share of a step before the first and after the last band), as d3's band scale.
 */
export function bandScale(n: number, range: readonly [number, number], paddingInner = 0.2, paddingOuter = 0.1): Band {
  const [r0, r1] = range;
  const count = Math.max(0, Math.floor(n));
  const inner = clamp(paddingInner, 0, 1);
  const outer = Math.max(0, paddingOuter);
  const denominator = Math.max(1, count - inner + 2 * outer);
  const step = (r1 - r0) / denominator;
  const bandwidth = step * (1 - inner);
  const start = r0 + step * outer;
  return {
    x: (i) => start + i * step,
    centre: (i) => start + i * step + bandwidth / 2,
    bandwidth,
    step,
  };
}

export function clamp(v: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, v));
}

export interface BarGeometry {
  x: number;
  y: number;
  width: number;
  height: number;
}

/** A bar from the baseline (value 0) to `value`; null values draw nothing. Negative values
 * are not expected (shares, counts) and are drawn as zero-height. */
export function barGeometry(
  value: number | null,
  index: number,
  band: Band,
  y: LinearScale,
): BarGeometry | null {
  if (value === null || !Number.isFinite(value)) return null;
  const base = y(0);
  const top = y(Math.max(0, Math.min(value, y.domain[1])));
  return { x: band.x(index), y: Math.min(base, top), width: band.bandwidth, height: Math.abs(base - top) };
}

/** Consecutive segments of a stacked bar: [3, 2, 5] → starts 0, 3, 5 with those sizes
 * (negative or missing values take no room). */
export function stackSegments(values: readonly number[]): { start: number; size: number }[] {
  const out: { start: number; size: number }[] = [];
  let start = 0;
  for (const v of values) {
    const size = Number.isFinite(v) && v > 0 ? v : 0;
    out.push({ start, size });
    start += size;
  }
  return out;
}
