import type { QueryPoint, VideoObject } from "../../api/queriesApi";
import { MarkerIcon } from "./QueryLegend";
import { QUERY_KINDS, countByObjectAndKind, kindLabel, queryFrames } from "./queryModel";

/** Queries of the whole video per object and kind. */
export function QueryCounts({ queries, objects }: { queries: readonly QueryPoint[]; objects: readonly VideoObject[] }) {
  const { rows, totals } = countByObjectAndKind(queries, objects);
  const frames = queryFrames(queries);
  return (
    <section className="card workbench-card" aria-labelledby="counts-title">
      <h2 id="counts-title">Queries per object and kind</h2>
      {/* Scrolls inside its card on narrow screens instead of widening the page. */}
      <div className="table-scroll">
      <table className="data-table" aria-label="Queries per object and kind">
        <thead>
          <tr>
            <th scope="col">Object</th>
            {QUERY_KINDS.map((k) => (
              <th scope="col" key={k} className="num">
                <MarkerIcon kind={k} size={12} /> {kindLabel(k)}
              </th>
            ))}
            <th scope="col" className="num">
              Total
            </th>
          </tr>
        </thead>
        <tbody>
          {rows.map((r) => (
            <tr key={String(r.objectId)}>
              <th scope="row" className="nowrap" title={r.moving === null ? undefined : r.moving ? "moving" : "stationary (counts as background)"}>
                {r.color && <span className="swatch" style={{ background: r.color }} aria-hidden="true" />}
                {r.name}
              </th>
              {QUERY_KINDS.map((k) => (
                <td key={k} className="num">
                  {r.counts[k] || <span className="muted">0</span>}
                </td>
              ))}
              <td className="num">{r.total}</td>
            </tr>
          ))}
        </tbody>
        <tfoot>
          <tr>
            <th scope="row" className="nowrap">
              {totals.name}
            </th>
            {QUERY_KINDS.map((k) => (
              <td key={k} className="num">
                {totals.counts[k]}
              </td>
            ))}
            <td className="num">{totals.total}</td>
          </tr>
        </tfoot>
      </table>
      </div>
      <p className="muted small">
        {frames.length === 0
          ? "No queries yet."
          : `On ${frames.length === 1 ? "frame" : "frames"} ${frames.map((f) => `${String(f.frame)} (${String(f.count)})`).join(", ")}.`}
      </p>
    </section>
  );
}
