import { useEffect, useRef, useState, type SubmitEvent } from "react";
import { ApiError } from "../api/errors";
import { ConfirmButton } from "./ConfirmButton";
import { ErrorNotice } from "./ErrorNotice";

/** Rename in place: "Rename" opens a field with the current name; Enter saves, Esc cancels. */
export function RenameControl({
  what,
  name,
  pending,
  error,
  onRename,
  onReset,
}: {
  /** "dataset", "video": for the labels. */
  what: string;
  name: string;
  pending: boolean;
  error: unknown;
  onRename: (name: string, done: () => void) => void;
  onReset: () => void;
}) {
  const [editing, setEditing] = useState(false);
  const [value, setValue] = useState(name);
  const input = useRef<HTMLInputElement>(null);
  useEffect(() => {
    if (editing) input.current?.select();
  }, [editing]);
  if (!editing) {
    return (
      <button
        type="button"
        className="button"
        onClick={() => {
          setValue(name);
          onReset();
          setEditing(true);
        }}
      >
        Rename
      </button>
    );
  }
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const next = value.trim();
    if (!next || next === name) {
      setEditing(false);
      return;
    }
    onRename(next, () => setEditing(false));
  };
  return (
    <form className="rename-form" onSubmit={submit} aria-label={`Rename ${what}`}>
      <label className="field-inline">
        <span>New name</span>
        <input
          ref={input}
          value={value}
          maxLength={128}
          required
          onChange={(e) => setValue(e.target.value)}
          onKeyDown={(e) => {
            if (e.key === "Escape") setEditing(false);
          }}
        />
      </label>
      <button type="submit" className="button button-primary" disabled={pending}>
        Save
      </button>
      <button type="button" className="button button-quiet" onClick={() => setEditing(false)}>
        Cancel
      </button>
      {error !== null && error !== undefined && <ErrorNotice error={error} />}
    </form>
  );
}

/**
 * Delete with a question first. When the server refuses because people are working on it
 * right now (409 active_leases), its message is shown with the choice to delete anyway.
 */
export function DeleteControl({
  what,
  consequence,
  pending,
  error,
  onDelete,
}: {
  /** "dataset 'street'": for the labels. */
  what: string;
  /** What goes with it, in a few words ("its 3 videos, their frames and labels"). */
  consequence: string;
  pending: boolean;
  error: unknown;
  onDelete: (force: boolean) => void;
}) {
  const busy = error instanceof ApiError && error.code === "active_leases";
  return (
    <div className="delete-control">
      <ConfirmButton
        label={`Delete ${what}`}
        question={`Delete ${consequence}? This cannot be undone.`}
        confirmLabel="Delete"
        disabled={pending}
        onConfirm={() => onDelete(false)}
      />
      {busy ? (
        <div className="notice notice-error" role="alert">
          {error.message}{" "}
          <button type="button" className="button button-small button-danger" disabled={pending} onClick={() => onDelete(true)}>
            Delete anyway
          </button>
        </div>
      ) : (
        error !== null && error !== undefined && <ErrorNotice error={error} />
      )}
    </div>
  );
}
