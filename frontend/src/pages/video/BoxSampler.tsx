import { useState, type SubmitEvent } from "react";
import { useSampleBoxes } from "../../api/queriesHooks";
import { ErrorNotice } from "../../components/ErrorNotice";
import { BOX_DEFAULTS, parseBoxForm, type BoxForm } from "./queryModel";
import { SamplingReport } from "./SamplingReport";
import type { QueryTools } from "./useQueryTools";

/**
 * For videos without masks: random points in boxes drawn on the frame, split between
 * foreground and background boxes by the foreground share.
 */
export function BoxSampler({ tools }: { tools: QueryTools }) {
  const [form, setForm] = useState<BoxForm>(() => ({ ...BOX_DEFAULTS, queryFrames: String(tools.drawnFrame ?? 0) }));
  const [invalid, setInvalid] = useState<string | null>(null);
  const sample = useSampleBoxes(tools.video.id);
  const drawing = tools.tool === "draw-box";

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const parsed = parseBoxForm(form, tools.boxes, tools.video.num_frames);
    if (!parsed.ok) {
      setInvalid(parsed.error);
      return;
    }
    setInvalid(null);
    sample.mutate(parsed.value, { onSuccess: (r) => tools.setLastRun(r) });
  };

  const field = (key: keyof BoxForm, label: string, props: { step?: string; text?: boolean; hint?: string }) => (
    <label className="field">
      <span>{label}</span>
      <input
        type={props.text ? "text" : "number"}
        step={props.step}
        value={form[key]}
        onChange={(e) => setForm({ ...form, [key]: e.target.value })}
      />
      {props.hint && <span className="field-hint">{props.hint}</span>}
    </label>
  );

  return (
    <section className="card workbench-card" aria-labelledby="boxes-title">
      <h2 id="boxes-title">Box sampling (no masks)</h2>
      <p className="muted small">
        Draw foreground boxes around the moving objects and, optionally, background boxes; the points are drawn uniformly
        inside them. Without background boxes, background points come from outside the foreground boxes.
      </p>
      <div className="tool-row" role="group" aria-label="Box tool">
        <button
          type="button"
          className={drawing ? "button button-primary" : "button"}
          aria-pressed={drawing}
          onClick={() => tools.toggleTool("draw-box")}
        >
          Draw boxes
        </button>
        <label className="field-inline">
          <input
            type="radio"
            name="box-kind"
            checked={tools.boxKind === "foreground"}
            onChange={() => tools.setBoxKind("foreground")}
          />
          Foreground
        </label>
        <label className="field-inline">
          <input
            type="radio"
            name="box-kind"
            checked={tools.boxKind === "background"}
            onChange={() => tools.setBoxKind("background")}
          />
          Background
        </label>
      </div>
      {tools.boxes.length === 0 ? (
        <p className="muted small">No boxes yet: press “Draw boxes” and drag on the frame.</p>
      ) : (
        <ul className="report-list" aria-label="Sampling boxes">
          {tools.boxes.map((b, i) => (
            <li key={`${String(i)}-${String(b.x0)}-${String(b.y0)}`}>
              <span className={b.kind === "foreground" ? "tag tag-moving" : "tag"}>{b.kind}</span>{" "}
              <span className="mono">
                [{b.x0}, {b.y0}, {b.x1}, {b.y1})
              </span>{" "}
              <button
                type="button"
                className="button button-quiet button-small"
                aria-label={`Remove ${b.kind} box ${String(i + 1)}`}
                onClick={() => tools.setBoxes(tools.boxes.filter((_, j) => j !== i))}
              >
                Remove
              </button>
            </li>
          ))}
        </ul>
      )}
      <form onSubmit={submit} aria-label="Box sampling parameters">
        <div className="param-grid">
          {field("n", "Number of points", { step: "1" })}
          {field("foregroundShare", "Foreground share", { step: "any", hint: "0–1 of the points" })}
          {field("seed", "Seed", { step: "1" })}
          {field("queryFrames", "Query frames", { text: true, hint: "e.g. 0, 24, 48" })}
        </div>
        <div className="form-actions">
          <button type="submit" className="button button-primary" disabled={sample.isPending}>
            {sample.isPending ? "Sampling…" : "Sample in boxes"}
          </button>
        </div>
      </form>
      {invalid && (
        <div role="alert" className="notice notice-error">
          {invalid}
        </div>
      )}
      {sample.isError && <ErrorNotice error={sample.error} title="Sampling failed:" />}
      {tools.lastRun && !tools.hasMasks && <SamplingReport result={tools.lastRun} objects={tools.objects} />}
    </section>
  );
}
