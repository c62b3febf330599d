import { useState, type SubmitEvent } from "react";
import { useSampleBoxes } from "../../api/queriesHooks";
import { ErrorNotice } from "../../components/ErrorNotice";
import { BOX_DEFAULTS, framesWithBoxes, nearestFrameWithBoxes, parseBoxForm, type BoxForm } from "./queryModel";
import { SamplingReport } from "./SamplingReport";
import type { QueryTools } from "./useQueryTools";

/**
 * For videos without masks: random points in boxes drawn on each query frame, split between
 * foreground and background boxes by the foreground share. Boxes belong to the frame they were
 * drawn on (objects move); another frame gets boxes by drawing, or by an explicit copy that the
 * admin then adjusts (drag a box to move it).
 */
export function BoxSampler({ tools, onGo }: { tools: QueryTools; onGo: (t: number) => void }) {
  const [form, setForm] = useState<BoxForm>(BOX_DEFAULTS);
  const [invalid, setInvalid] = useState<string | null>(null);
  const sample = useSampleBoxes(tools.video.id);
  const drawing = tools.tool === "draw-box";
  const here = tools.drawnFrame;
  const withBoxes = framesWithBoxes(tools.boxesByFrame);
  const copyFrom = here === null ? null : nearestFrameWithBoxes(tools.boxesByFrame, here);
  const copyCount = copyFrom === null ? 0 : (tools.boxesByFrame.get(copyFrom)?.length ?? 0);

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const parsed = parseBoxForm(form, tools.boxesByFrame, tools.video.num_frames);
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
        Boxes belong to the frame they are drawn on: objects move, so each query frame needs its own. Draw foreground boxes
        around the moving objects and, optionally, background boxes; the points are drawn uniformly inside them. Without
        background boxes, background points come from outside the frame&apos;s foreground boxes. Drag a box to move it.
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
      <h3 id="boxes-here-title">Boxes on frame {here ?? "…"}</h3>
      {tools.boxes.length === 0 ? (
        <div className="box-empty">
          <p className="muted small">No boxes on this frame yet: press “Draw boxes” and drag on the frame.</p>
          {copyFrom !== null && here !== null && (
            <button type="button" className="button button-small" onClick={() => tools.copyBoxes(copyFrom, here)}>
              Copy the {copyCount} {copyCount === 1 ? "box" : "boxes"} of frame {copyFrom} here
            </button>
          )}
        </div>
      ) : (
        <ul className="report-list" aria-labelledby="boxes-here-title">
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
                onClick={() => here !== null && tools.setFrameBoxes(here, tools.boxes.filter((_, j) => j !== i))}
              >
                Remove
              </button>
            </li>
          ))}
        </ul>
      )}
      {withBoxes.length > 0 && (
        <div className="query-frames" role="group" aria-label="Frames with boxes">
          <span className="muted small">Frames with boxes:</span>
          {withBoxes.map(({ frame, count }) => (
            <button
              key={frame}
              type="button"
              className={`button button-small${frame === here ? " is-current" : ""}`}
              aria-current={frame === here ? "true" : undefined}
              onClick={() => onGo(frame)}
            >
              {frame} · {count} {count === 1 ? "box" : "boxes"}
            </button>
          ))}
        </div>
      )}
      <form onSubmit={submit} aria-label="Box sampling parameters">
        <div className="param-grid">
          {field("n", "Number of points", { step: "1" })}
          {field("foregroundShare", "Foreground share", { step: "any", hint: "0–1 of the points" })}
          {field("seed", "Seed", { step: "1" })}
          {field("queryFrames", "Query frames", {
            text: true,
            hint: withBoxes.length > 0 ? `empty: the frames with boxes (${withBoxes.map((f) => String(f.frame)).join(", ")})` : "empty: the frames with boxes",
          })}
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
