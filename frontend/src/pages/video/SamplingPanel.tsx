import { useState, type SubmitEvent } from "react";
import { useSampleQueries } from "../../api/queriesHooks";
import { ErrorNotice } from "../../components/ErrorNotice";
import { PAPER_DEFAULTS, SAMPLING_PRESETS, parseSamplingForm, type SamplingForm } from "./queryModel";
import { SamplingReport } from "./SamplingReport";
import type { QueryTools } from "./useQueryTools";

interface FieldSpec {
  key: keyof SamplingForm;
  label: string;
  hint: string;
  placeholder?: string;
  step?: string;
  text?: boolean;
}

const FIELDS: FieldSpec[] = [
  { key: "seed", label: "Seed", hint: "same seed, same points", step: "1" },
  { key: "everyK", label: "Every K frames", hint: "also frames K, 2K, … (LVOS: 100)", placeholder: "none", step: "1" },
  { key: "fractions", label: "Fractions of the length", hint: "e.g. 0.25, 0.5, 0.75 (Ego4D)", placeholder: "none", text: true },
  { key: "pointsPerArea", label: "Points per frame area", hint: "p = max(1, ⌊50 · area / frame area⌋)", step: "1" },
  { key: "cap", label: "Cap on p", hint: "LVOS 5, Ego4D 10", placeholder: "none", step: "1" },
  { key: "sobelThreshold", label: "Sobel threshold τ", hint: "gradient points need magnitude > τ", step: "any" },
  { key: "interiorMargin", label: "Interior margin (px)", hint: "distance from the mask boundary", step: "any" },
  { key: "backgroundMaxShare", label: "Background share below", hint: "of all queries", step: "any" },
  { key: "backgroundPoints", label: "Background points", hint: "at most; empty = as many as allowed", placeholder: "max", step: "1" },
];

/** The paper's sampler (§3.2): parameters with its defaults, a run, and the run's report. */
export function SamplingPanel({ tools }: { tools: QueryTools }) {
  const [form, setForm] = useState<SamplingForm>(PAPER_DEFAULTS);
  const [invalid, setInvalid] = useState<string | null>(null);
  const sample = useSampleQueries(tools.video.id);
  const replaceable = tools.queries.filter((q) => q.origin === "algorithmic" && !q.labelled).length;

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const parsed = parseSamplingForm(form);
    if (!parsed.ok) {
      setInvalid(parsed.error);
      return;
    }
    setInvalid(null);
    sample.mutate(parsed.value, { onSuccess: (r) => tools.setLastRun(r) });
  };

  return (
    <section className="card workbench-card" aria-labelledby="sampling-title">
      <h2 id="sampling-title">Sampling</h2>
      <p className="muted small">
        Per moving object and query frame: p gradient points (top Sobel magnitude in the mask interior) and p random
        interior points; background points on non-moving regions. A run replaces the {replaceable} unlabelled
        algorithmic {replaceable === 1 ? "query" : "queries"}; labelled and hand-placed or hand-edited ones stay.
      </p>
      <div className="presets" role="group" aria-label="Presets">
        {SAMPLING_PRESETS.map((p) => (
          <button key={p.name} type="button" className="button button-small" title={p.description} onClick={() => setForm(p.form)}>
            {p.name}
          </button>
        ))}
      </div>
      <form onSubmit={submit} aria-label="Sampling parameters">
        <div className="param-grid">
          {FIELDS.map((f) => (
            <label key={f.key} className="field">
              <span>{f.label}</span>
              <input
                type={f.text ? "text" : "number"}
                step={f.step}
                value={form[f.key]}
                placeholder={f.placeholder}
                onChange={(e) => setForm({ ...form, [f.key]: e.target.value })}
              />
              <span className="field-hint">{f.hint}</span>
            </label>
          ))}
        </div>
        <div className="form-actions">
          <button type="submit" className="button button-primary" disabled={sample.isPending || !tools.hasMasks}>
            {sample.isPending ? "Sampling…" : "Sample queries"}
          </button>
          <button type="button" className="button button-quiet" onClick={() => setForm(PAPER_DEFAULTS)}>
            Paper defaults
          </button>
          {!tools.hasMasks && <span className="muted small">Import masks first, or use the box sampler.</span>}
        </div>
      </form>
      {invalid && (
        <div role="alert" className="notice notice-error">
          {invalid}
        </div>
      )}
      {sample.isError && <ErrorNotice error={sample.error} title="Sampling failed:" />}
      {tools.lastRun && <SamplingReport result={tools.lastRun} objects={tools.objects} />}
    </section>
  );
}
