import { useEffect, useRef, useState } from "react";
import { errorMessage } from "../../api/errors";
import type { Conflict } from "../../refine/autosave";
import { formatDateTime } from "../../format";

/** Someone saved this track meanwhile: keep this version on top of theirs, or load theirs. */
export function ConflictDialog({
  conflict,
  onKeepMine,
  onTakeTheirs,
}: {
  conflict: Conflict;
  onKeepMine: (headId: number) => void;
  onTakeTheirs: () => Promise<void>;
}) {
  const first = useRef<HTMLButtonElement>(null);
  const [error, setError] = useState<string | null>(null);
  const [busy, setBusy] = useState(false);
  useEffect(() => {
    first.current?.focus();
  }, []);
  const head = conflict.head;
  return (
    <div className="overlay-backdrop">
      <div role="alertdialog" aria-modal="true" aria-labelledby="conflict-title" className="overlay conflict">
        <h2 id="conflict-title">This track changed while you worked on it</h2>
        <p>
          {head
            ? `Revision ${String(head.id)} was saved by ${head.author ?? "someone"} on ${formatDateTime(head.created_at)}, on top of the version you started from.`
            : conflict.message}{" "}
          Nothing was overwritten: both versions are kept.
        </p>
        {error && <div className="notice notice-error">{error}</div>}
        <div className="row-actions">
          <button
            ref={first}
            type="button"
            className="button button-primary"
            disabled={busy || !head}
            onClick={() => {
              if (head) onKeepMine(head.id);
            }}
          >
            Keep mine (save it on top)
          </button>
          <button
            type="button"
            className="button"
            disabled={busy}
            onClick={() => {
              setBusy(true);
              onTakeTheirs()
                .catch((err: unknown) => {
                  setError(errorMessage(err));
                })
                .finally(() => {
                  setBusy(false);
                });
            }}
          >
            Load theirs (drop my unsaved edits)
          </button>
        </div>
      </div>
    </div>
  );
}
