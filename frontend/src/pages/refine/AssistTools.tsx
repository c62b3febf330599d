import type { AssistMode } from "../../api/refineApi";
import { describeAction } from "../../keymap";

/** The assist group of the refiner's tools: fill, mode, confirm, step to what needs checking. */
export function AssistTools({
  readOnly,
  enabled,
  busy,
  mode,
  onMode,
  onAssist,
  onConfirm,
  onConfirmSpan,
  onNext,
  counts,
}: {
  readOnly: boolean;
  /** The queue allows assist (proposals already made can be confirmed either way). */
  enabled: boolean;
  busy: boolean;
  mode: AssistMode;
  onMode: (m: AssistMode) => void;
  onAssist: () => void;
  onConfirm: () => void;
  onConfirmSpan: () => void;
  onNext: () => void;
  counts: { unconfirmed: number; notFilled: number; confirmed: number };
}) {
  return (
    <fieldset className="assist-tools" aria-label="Assist">
      <legend className="small muted">Assist</legend>
      <div className="tool-group">
        <button type="button" className="button" disabled={readOnly || !enabled || busy} onClick={onAssist} title={describeAction("refine:assist")}>
          {busy ? "Assisting…" : "Fill span"}
        </button>
        <select aria-label="Assist mode" value={mode} disabled={readOnly || !enabled} onChange={(e) => onMode(e.target.value === "linear" ? "linear" : "flow")}>
          <option value="flow">flow</option>
          <option value="linear">linear</option>
        </select>
      </div>
      <div className="tool-group">
        <button type="button" className="button" disabled={readOnly || counts.unconfirmed === 0} onClick={onConfirm} title={describeAction("refine:confirm")}>
          Confirm
        </button>
        <button type="button" className="button" disabled={readOnly || counts.unconfirmed === 0} onClick={onConfirmSpan} title={describeAction("refine:confirm-span")}>
          Confirm span
        </button>
        <button
          type="button"
          className="button"
          disabled={counts.unconfirmed + counts.notFilled === 0}
          onClick={onNext}
          title={describeAction("refine:next-check")}
        >
          Next to check
        </button>
      </div>
      <p className="small muted" data-testid="assist-counts">
        {counts.unconfirmed} unconfirmed · {counts.notFilled} not filled · {counts.confirmed} confirmed
      </p>
    </fieldset>
  );
}
