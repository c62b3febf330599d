import { QUERY_KINDS, type QueryKind } from "../../api/queriesApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { describeAction } from "../../keymap";
import { MarkerIcon } from "./QueryLegend";
import { kindLabel, queryFrames } from "./queryModel";
import type { QueryTools } from "./useQueryTools";

const fmt = (v: number) => v.toFixed(2);

/** The side panel of the admin's query tools: tool, layers, the selected query, legends. */
export function QueryPanel({ tools, onGo }: { tools: QueryTools; onGo: (t: number) => void }) {
  const { tool, layers, selected, onFrame, objects, hasMasks, drawnFrame } = tools;
  const frames = queryFrames(tools.queries);
  const objectName = (id: number | null) => objects.find((o) => o.id === id)?.name ?? "none";

  return (
    <aside className="query-panel card" aria-label="Query tools">
      <section className="panel-section">
        <h2>Query points</h2>
        <div className="tool-row">
          <button
            type="button"
            className={tool === "add-query" ? "button button-primary" : "button"}
            aria-pressed={tool === "add-query"}
            onClick={() => tools.toggleTool("add-query")}
            title={describeAction("queries:add")}
          >
            Add query
          </button>
          <button
            type="button"
            className="button"
            onClick={tools.deleteSelected}
            disabled={!selected || tools.locked || tools.busy}
            title={tools.locked ? "A labelled query cannot be deleted" : describeAction("queries:delete")}
          >
            Delete
          </button>
        </div>
        <p className="tool-hint small" role="status">
          {tool === "add-query"
            ? `Click on the frame to add a manual query on frame ${String(drawnFrame ?? "")}. Esc cancels.`
            : tool === "draw-box"
              ? "Drag on the frame to draw a sampling box on this frame; drag a box to move it."
              : "Click a marker to select it, drag it to move it (labelled ones are locked)."}
        </p>
        <fieldset className="layers">
          <legend className="field-label">Show</legend>
          <label>
            <input
              type="checkbox"
              checked={layers.masks && hasMasks}
              disabled={!hasMasks}
              onChange={(e) => tools.setLayers({ ...layers, masks: e.target.checked })}
            />{" "}
            Masks <kbd>M</kbd>
          </label>
          <label>
            <input type="checkbox" checked={layers.queries} onChange={(e) => tools.setLayers({ ...layers, queries: e.target.checked })} />{" "}
            Queries
          </label>
          <label title="Queries of other frames, faint and not editable: their positions refer to another image">
            <input
              type="checkbox"
              checked={layers.otherFrames}
              onChange={(e) => tools.setLayers({ ...layers, otherFrames: e.target.checked })}
            />{" "}
            Other frames&apos; queries (dimmed)
          </label>
        </fieldset>
      </section>

      <section className="panel-section" aria-label="Selected query">
        <h3>Selected</h3>
        {selected ? (
          <div className="selected-query">
            <p className="selected-title">
              <MarkerIcon kind={selected.kind} /> Query #{selected.id}{" "}
              {selected.labelled && <span className="tag tag-locked">labelled · locked</span>}
            </p>
            <dl className="facts">
              <dt>Position</dt>
              <dd className="mono">
                ({fmt(selected.x)}, {fmt(selected.y)}) px
              </dd>
              <dt>Frame</dt>
              <dd>{selected.frame}</dd>
              <dt>Object</dt>
              <dd>{objectName(selected.object_id)}</dd>
              <dt>Origin</dt>
              <dd>{selected.origin}</dd>
            </dl>
            <label className="field-inline">
              <span>Kind</span>
              <select
                value={selected.kind}
                onChange={(e) => tools.retype(selected.id, e.target.value as QueryKind)}
                disabled={tools.busy || selected.labelled}
              >
                {QUERY_KINDS.map((k) => (
                  <option key={k} value={k}>
                    {kindLabel(k)}
                  </option>
                ))}
              </select>
            </label>
            {selected.labelled && (
              <p className="muted small" role="note">
                Locked: this query already has a task or labels, so it cannot be moved, re-typed or deleted (that would
                change what was labelled).
              </p>
            )}
          </div>
        ) : (
          <p className="muted small">Nothing selected.</p>
        )}
        {tools.actionError && <ErrorNotice error={new Error(tools.actionError)} />}
      </section>

      {frames.length > 0 && (
        <nav className="panel-section query-frames" aria-label="Query frames">
          <h3>Query frames</h3>
          {frames.map((f) => (
            <button
              key={f.frame}
              type="button"
              className={f.frame === drawnFrame ? "button button-small is-current" : "button button-small"}
              aria-current={f.frame === drawnFrame ? "true" : undefined}
              onClick={() => onGo(f.frame)}
              title={`${String(f.count)} ${f.count === 1 ? "query" : "queries"}`}
            >
              {f.frame}
            </button>
          ))}
        </nav>
      )}

      <section className="panel-section" aria-label="Queries on this frame">
        <h3>On this frame ({onFrame.length})</h3>
        {onFrame.length === 0 ? (
          <p className="muted small">No queries on frame {drawnFrame ?? "–"}.</p>
        ) : (
          <ul className="query-list">
            {onFrame.map((q) => (
              <li key={q.id}>
                <button
                  type="button"
                  className={q.id === selected?.id ? "query-item is-selected" : "query-item"}
                  aria-pressed={q.id === selected?.id}
                  onClick={() => tools.select(q.id === selected?.id ? null : q.id)}
                >
                  <MarkerIcon kind={q.kind} size={14} />
                  <span>
                    {kindLabel(q.kind)} #{q.id}
                  </span>
                  <span className="mono muted">
                    {fmt(q.x)}, {fmt(q.y)}
                  </span>
                </button>
              </li>
            ))}
          </ul>
        )}
      </section>
    </aside>
  );
}
