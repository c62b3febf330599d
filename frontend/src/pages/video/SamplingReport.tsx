import type { SamplingResult, VideoObject } from "../../api/queriesApi";
import { kindLabel, skipReason } from "./queryModel";

/** What a sampling run did (the server's report, in words). */
export function SamplingReport({ result, objects }: { result: SamplingResult; objects: readonly VideoObject[] }) {
  const { report } = result;
  // Report entries name objects by their label (the value in the masks).
  const byLabel = new Map(objects.map((o) => [o.label, o]));
  const name = (label: number | null) => (label === null ? "background" : (byLabel.get(label)?.name ?? `object ${String(label)}`));

  return (
    <section className="sampling-report" aria-label="Sampling report">
      <h3>Last run (#{result.run_id})</h3>
      <dl className="report-summary">
        <div>
          <dt>Created</dt>
          <dd>{result.created}</dd>
        </div>
        <div>
          <dt>Removed</dt>
          <dd>{result.removed}</dd>
        </div>
        <div>
          <dt>Kept (labelled)</dt>
          <dd>{result.kept_labelled}</dd>
        </div>
        <div>
          <dt>Duplicates skipped</dt>
          <dd>{result.skipped_duplicates}</dd>
        </div>
      </dl>
      <p className="small">
        Query frames: {report.query_frames.join(", ")} · background points: {report.background_target} of{" "}
        {report.background_allowed} allowed
      </p>

      {report.counts.length > 0 && (
        <table className="data-table compact" aria-label="Points per object and query frame">
          <thead>
            <tr>
              <th scope="col">Frame</th>
              <th scope="col">Object</th>
              <th scope="col" className="num">
                Area (px)
              </th>
              <th scope="col" className="num" title="p = max(1, ⌊points per area · area / frame area⌋), then the cap">
                p
              </th>
              <th scope="col" className="num">
                Gradient
              </th>
              <th scope="col" className="num">
                Random
              </th>
            </tr>
          </thead>
          <tbody>
            {report.counts.map((c) => (
              <tr key={`${String(c.frame)}-${String(c.object_id)}`}>
                <td>{c.frame}</td>
                <td>{name(c.object_id)}</td>
                <td className="num">{c.area.toLocaleString("en")}</td>
                <td className="num">{c.p}</td>
                <td className="num">{c.gradient}</td>
                <td className="num">{c.random}</td>
              </tr>
            ))}
          </tbody>
        </table>
      )}

      <h4>Skipped objects</h4>
      {report.skipped.length === 0 ? (
        <p className="muted small">None.</p>
      ) : (
        <ul className="report-list" aria-label="Skipped objects">
          {report.skipped.map((s) => (
            <li key={`${String(s.frame)}-${String(s.object_id)}`}>
              {name(s.object_id)} at frame {s.frame}: <strong>{skipReason(s.reason)}</strong>
            </li>
          ))}
        </ul>
      )}

      <h4>Shortfalls</h4>
      {report.shortfalls.length === 0 ? (
        <p className="muted small">None: every object got the points it was due.</p>
      ) : (
        <ul className="report-list" aria-label="Shortfalls">
          {report.shortfalls.map((s) => (
            <li key={`${String(s.frame)}-${String(s.object_id)}-${s.kind}`}>
              {name(s.object_id)} at frame {s.frame}: {kindLabel(s.kind).toLowerCase()} {s.got} of {s.wanted}
              {s.kind === "gradient" ? " (too few interior pixels above τ)" : " (too few pixels)"}
            </li>
          ))}
        </ul>
      )}
    </section>
  );
}
