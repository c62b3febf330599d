import { useEffect, useMemo, useRef, useState } from "react";
import { copyText } from "../../copyText";
import { mturkSubmission } from "../../phase1/platform";

const AUTO_SUBMIT_SECONDS = 3;

/**
 * The end of a segment: the completion code, and the way back to the crowd platform. For MTurk
 * (turkSubmitTo in the link) the externalSubmit form is posted automatically after a short
 * countdown, or at once with the button; with a redirect URL (e.g. Prolific) a button leads back.
 */
export function CompletionScreen({
  code,
  redirectUrl,
  params,
  autoSubmit = true,
  onPlatformPosted,
  onAnother,
}: {
  code: string;
  redirectUrl: string | null;
  params: Record<string, string>;
  /** Post the MTurk form by itself (not again after a reload that follows the first post). */
  autoSubmit?: boolean;
  onPlatformPosted?: () => void;
  onAnother?: () => void;
}) {
  const mturk = useMemo(() => mturkSubmission(params, code), [params, code]);
  const form = useRef<HTMLFormElement>(null);
  const [left, setLeft] = useState(mturk && autoSubmit ? AUTO_SUBMIT_SECONDS : 0);
  const [copied, setCopied] = useState(false);
  const sent = useRef(false);

  useEffect(() => {
    if (!mturk || !autoSubmit || sent.current) return;
    if (left <= 0) {
      sent.current = true;
      onPlatformPosted?.();
      form.current?.submit();
      return;
    }
    const t = window.setTimeout(() => setLeft((n) => n - 1), 1000);
    return () => window.clearTimeout(t);
  }, [mturk, autoSubmit, left, onPlatformPosted]);

  const copy = () => {
    void copyText(code).then(setCopied);
  };

  return (
    <div className="completion card">
      <div className="completion-check" aria-hidden="true">
        ✓
      </div>
      <h1>Thank you — this part is done</h1>
      <p className="muted">Your answers are saved. This part can no longer be changed.</p>
      <div className="completion-code-box">
        <span className="field-label" id="completion-code-label">
          Your completion code
        </span>
        <output className="completion-code" aria-labelledby="completion-code-label">
          {code}
        </output>
        <button type="button" className="button" onClick={copy}>
          {copied ? "Copied" : "Copy"}
        </button>
      </div>
      {mturk ? (
        <form ref={form} method="POST" action={mturk.action} className="completion-actions">
          {Object.entries(mturk.fields).map(([name, value]) => (
            <input key={name} type="hidden" name={name} value={value} />
          ))}
          <p className="muted">
            {!autoSubmit
              ? "If Mechanical Turk has not taken your work yet, send it with this button."
              : left > 0
                ? `Sending your work to Mechanical Turk in ${String(left)} s…`
                : "Sending your work to Mechanical Turk…"}
          </p>
          <button
            type="submit"
            className="button button-big button-primary"
            onClick={() => {
              sent.current = true;
              onPlatformPosted?.();
            }}
          >
            Submit to Mechanical Turk
          </button>
        </form>
      ) : redirectUrl ? (
        <div className="completion-actions">
          <a className="button button-big button-primary" href={redirectUrl}>
            Return to the study platform
          </a>
        </div>
      ) : (
        <p className="muted">Paste this code where your crowd platform asks for it.</p>
      )}
      {onAnother && !mturk && (
        <div className="completion-more">
          <button type="button" className="button" onClick={onAnother}>
            Label another task
          </button>
        </div>
      )}
    </div>
  );
}
