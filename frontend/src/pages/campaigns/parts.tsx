import { useState } from "react";
import { copyText } from "../../copyText";

/** Small pieces shared by the campaign pages. */

export function StatusBadge({ status }: { status: string }) {
  const label: Record<string, string> = { active: "Active", paused: "Paused", closed: "Closed" };
  return <span className={`c-status c-status-${status}`}>{label[status] ?? status}</span>;
}

/** A read-only link with a Copy button. */
export function CopyField({ label, value }: { label: string; value: string }) {
  const [copied, setCopied] = useState(false);
  const id = `copy-${label.replace(/\W+/g, "-").toLowerCase()}`;
  return (
    <div className="copy-field">
      <label htmlFor={id} className="field-label">
        {label}
      </label>
      <div className="copy-row">
        <input id={id} type="text" readOnly value={value} onFocus={(e) => e.currentTarget.select()} />
        <button
          type="button"
          className="button"
          onClick={() => {
            void copyText(value).then(setCopied);
          }}
        >
          {copied ? "Copied" : "Copy"}
        </button>
      </div>
    </div>
  );
}

export function Meter({ value, max, label }: { value: number; max: number; label: string }) {
  const pct = max > 0 ? Math.round((100 * value) / max) : 0;
  return (
    <span className="c-meter">
      <progress value={value} max={Math.max(1, max)} aria-label={label} />
      <span className="c-meter-text">
        {value} / {max}
        <span className="muted"> ({pct}%)</span>
      </span>
    </span>
  );
}
