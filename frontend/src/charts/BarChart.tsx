import { bandScale, barGeometry, linearScale, zeroBasedTicks } from "./scale";
import "./charts.css";

export interface Bar {
  label: string;
  /** null = no value (drawn as "–", no bar). */
  value: number | null;
  /** Extra class of the bar's group (colours per bar). */
  className?: string;
}

export interface BarChartProps {
  bars: Bar[];
  /** Screen-reader summary of what the chart shows; the values are appended. */
  title: string;
  format: (value: number) => string;
  /** Fix the top of the axis (e.g. 100 for shares); otherwise a nice ceiling above the max. */
  max?: number;
  width?: number;
  height?: number;
  /** Counts: ticks at whole numbers only. */
  integer?: boolean;
  /** Tick label formatter (defaults to `format`). */
  tickFormat?: (value: number) => string;
}

const MARGIN = { top: 22, right: 12, bottom: 34, left: 44 };

/**
 * A plain SVG bar chart. The numbers are also in a table next to it (the callers' job); the
 * SVG is one image to assistive technology, labelled with every value.
 */
export function BarChart({
  bars,
  title,
  format,
  max,
  integer = false,
  width = 520,
  height = 240,
  tickFormat = format,
}: BarChartProps) {
  const dataMax = Math.max(0, ...bars.map((b) => b.value ?? 0));
  const ticks = zeroBasedTicks(max ?? dataMax, 4, integer ? 1 : 0);
  const top = max ?? ticks[ticks.length - 1] ?? 1;
  const y = linearScale([0, top], [height - MARGIN.bottom, MARGIN.top]);
  const band = bandScale(bars.length, [MARGIN.left, width - MARGIN.right], 0.3, 0.15);
  const summary = `${title}: ${bars.map((b) => `${b.label} ${b.value === null ? "no value" : format(b.value)}`).join(", ")}`;

  return (
    <svg
      className="bar-chart"
      viewBox={`0 0 ${width} ${height}`}
      role="img"
      aria-label={summary}
      preserveAspectRatio="xMidYMid meet"
    >
      <title>{summary}</title>
      <g className="axis" aria-hidden="true">
        {ticks.map((t) => (
          <g key={t} transform={`translate(0 ${y(t)})`}>
            <line x1={MARGIN.left} x2={width - MARGIN.right} className={t === 0 ? "baseline" : "grid"} />
            <text x={MARGIN.left - 6} dy="0.32em" textAnchor="end">
              {tickFormat(t)}
            </text>
          </g>
        ))}
      </g>
      <g aria-hidden="true">
        {bars.map((b, i) => {
          const g = barGeometry(b.value, i, band, y);
          return (
            <g key={b.label} className={b.className ? `bar ${b.className}` : "bar"} data-label={b.label} data-value={b.value ?? ""}>
              {g && <rect x={g.x} y={g.y} width={g.width} height={g.height} rx={2} />}
              <text className="bar-value" x={band.centre(i)} y={(g ? g.y : y(0)) - 6} textAnchor="middle">
                {b.value === null ? "–" : format(b.value)}
              </text>
              <text className="bar-label" x={band.centre(i)} y={height - MARGIN.bottom + 18} textAnchor="middle">
                {b.label}
              </text>
            </g>
          );
        })}
      </g>
    </svg>
  );
}
