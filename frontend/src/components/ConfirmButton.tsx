import { useEffect, useRef, useState, type ReactNode } from "react";

/**
 * A button for something that cannot be undone or that affects others (delete, disable): the
 * first click asks, in place, with the consequence spelled out; only "Yes" does it.
 */
export function ConfirmButton({
  label,
  ariaLabel,
  question,
  confirmLabel,
  onConfirm,
  disabled,
  danger = true,
  small = false,
}: {
  label: string;
  /** The accessible name when the visible label needs its context ("Disable" → "Disable Ada"). */
  ariaLabel?: string;
  question: ReactNode;
  confirmLabel: string;
  onConfirm: () => void;
  disabled?: boolean;
  danger?: boolean;
  small?: boolean;
}) {
  const [asking, setAsking] = useState(false);
  const yes = useRef<HTMLButtonElement>(null);
  useEffect(() => {
    if (asking) yes.current?.focus();
  }, [asking]);
  const size = small ? " button-small" : "";
  if (!asking) {
    return (
      <button type="button" className={`button${size}${danger ? " button-danger-quiet" : ""}`} disabled={disabled} aria-label={ariaLabel} onClick={() => setAsking(true)}>
        {label}
      </button>
    );
  }
  return (
    <span className="confirm" role="group" aria-label={ariaLabel ?? label}>
      <span className="confirm-question">{question}</span>
      <button
        ref={yes}
        type="button"
        className={`button${size}${danger ? " button-danger" : " button-primary"}`}
        disabled={disabled}
        onClick={() => {
          setAsking(false);
          onConfirm();
        }}
      >
        {confirmLabel}
      </button>
      <button type="button" className={`button button-quiet${size}`} onClick={() => setAsking(false)}>
        Cancel
      </button>
    </span>
  );
}
