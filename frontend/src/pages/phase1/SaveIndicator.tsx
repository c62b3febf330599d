import { statusText, type SaveStatus } from "../../phase1/sender";

/** "Saved" / "Saving…" / "Offline — N pending", announced politely. */
export function SaveIndicator({ status }: { status: SaveStatus }) {
  return (
    <div className={`save-status save-${status.state}`} role="status" aria-live="polite" aria-label="Save status">
      <span className="save-dot" aria-hidden="true" />
      <span>{statusText(status)}</span>
    </div>
  );
}
