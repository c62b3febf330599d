import type { VideoObject } from "../../api/queriesApi";
import { MARKER_KINDS, MARKER_STYLES, type MarkerKind } from "../../canvas";
import { markerPath } from "../../canvas/annotations";

/** The marker of a kind as a small SVG, drawn from the same shape table as the canvas. */
export function MarkerIcon({ kind, size = 16 }: { kind: MarkerKind; size?: number }) {
  const style = MARKER_STYLES[kind];
  const c = size / 2;
  const r = size * 0.3;
  const pts = markerPath(style.shape, { x: c, y: c }, r);
  const common = { fill: style.color, stroke: "#0b0d10", strokeWidth: 1.5 };
  return (
    <svg width={size} height={size} viewBox={`0 0 ${String(size)} ${String(size)}`} aria-hidden="true" focusable="false" className="marker-icon">
      {pts.length === 0 ? (
        <circle cx={c} cy={c} r={r} {...common} />
      ) : (
        <polygon points={pts.map((p) => `${String(p.x)},${String(p.y)}`).join(" ")} {...common} />
      )}
    </svg>
  );
}

export function KindLegend() {
  return (
    <ul className="legend" aria-label="Query kinds">
      {MARKER_KINDS.map((k) => (
        <li key={k}>
          <MarkerIcon kind={k} /> {MARKER_STYLES[k].label}
        </li>
      ))}
      <li className="muted">
        <span className="legend-ring" aria-hidden="true" /> outer ring: labelled (locked)
      </li>
    </ul>
  );
}

export function ObjectLegend({ objects }: { objects: readonly VideoObject[] }) {
  if (objects.length === 0) return <p className="muted small">No masks imported.</p>;
  return (
    <ul className="legend" aria-label="Objects">
      {objects.map((o) => (
        <li key={o.id}>
          <span className="swatch" style={{ background: o.color }} aria-hidden="true" />
          <span>{o.name}</span>
          <span className={o.is_moving ? "tag tag-moving" : "tag"}>{o.is_moving ? "moving" : "stationary"}</span>
          <span className="muted" title="Frames where the object is in the mask">
            {o.frames_present} frames
          </span>
        </li>
      ))}
    </ul>
  );
}

/** Under the frame: what the markers and the mask colours mean. */
export function LegendBar({ objects, masksShown }: { objects: readonly VideoObject[]; masksShown: boolean }) {
  return (
    <div className="legend-bar" role="group" aria-label="Legend">
      <KindLegend />
      {masksShown && <ObjectLegend objects={objects} />}
    </div>
  );
}
