import type { ReviewTrack } from "../../api/refineApi";
import { trackColour } from "../../canvas/trackDraw";
import { describeAction } from "../../keymap";

/** What a track's newest revision is, in words: consensus, refined or imported. */
function revisionKind(t: ReviewTrack): string {
  const source = t.head?.source ?? null;
  if (source === "phase1-consensus") return "phase-1 consensus";
  if (source === "refine") return `refined (phase ${String(t.head?.phase ?? 2)})`;
  return source ? `imported (${source})` : `phase ${String(t.head?.phase ?? 1)}`;
}

/**
 * The tracks drawn over the frame: one colour each (the same order as on the review page), a
 * toggle for all of them, and how to read the marks.
 */
export function TrackLegend({
  tracks,
  shown,
  onShown,
  zoom,
  onZoom,
}: {
  tracks: readonly ReviewTrack[];
  shown: boolean;
  onShown: (shown: boolean) => void;
  zoom: number;
  onZoom: (how: "in" | "out" | "reset") => void;
}) {
  return (
    <div className="track-legend" aria-label="Tracks drawn on the frame" role="group">
      <label className="field-inline small" title={describeAction("queries:tracks")}>
        <input type="checkbox" checked={shown} disabled={tracks.length === 0} onChange={(e) => onShown(e.target.checked)} />
        Tracks ({tracks.length === 0 ? "none has a revision yet" : String(tracks.length)})
      </label>
      {shown && tracks.length > 0 && (
        <>
          <ul className="track-chips" aria-label="Track colours">
            {tracks.map((t, i) => (
              <li key={t.track_id} title={`Track ${String(t.track_id)}: ${revisionKind(t)}`}>
                <span className="swatch" style={{ background: trackColour(i) }} aria-hidden="true" />
                Track {t.track_id} <span className="muted">{revisionKind(t)}</span>
              </li>
            ))}
          </ul>
          <span className="muted small">dot: visible · dashed ring: hidden · tail: nearby frames · shaded disc: spread of the workers’ clicks</span>
        </>
      )}
      <span className="zoom-buttons" role="group" aria-label="Zoom">
        <button type="button" className="button button-small" onClick={() => onZoom("out")} title={describeAction("zoom:out")} aria-label="Zoom out">
          −
        </button>
        <button type="button" className="button button-small" onClick={() => onZoom("reset")} title={describeAction("zoom:reset")} data-testid="zoom-level">
          {zoom <= 1.001 ? "Fit" : `${zoom.toFixed(1)}×`}
        </button>
        <button type="button" className="button button-small" onClick={() => onZoom("in")} title={describeAction("zoom:in")} aria-label="Zoom in">
          +
        </button>
      </span>
    </div>
  );
}
