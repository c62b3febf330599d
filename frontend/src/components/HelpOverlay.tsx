import { useRef } from "react";
import { useDialogFocus } from "../hooks/useDialogFocus";
import { formatKey, groupedShortcuts, type Keymap } from "../keymap";

/**
 * Keyboard shortcut reference, rendered from the same keymap the binder uses. A modal: the focus
 * stays inside while it is open and goes back to where it was when it closes.
 */
export function HelpOverlay({
  onClose,
  namespaces,
  map,
}: {
  onClose: () => void;
  /** Which keymap namespaces to list (all when omitted). */
  namespaces?: readonly string[];
  map?: Keymap;
}) {
  const closeRef = useRef<HTMLButtonElement>(null);
  const dialogRef = useRef<HTMLDivElement>(null);
  useDialogFocus(dialogRef, closeRef);
  const groups = groupedShortcuts(map).filter((g) => !namespaces || namespaces.includes(g.namespace));
  return (
    <div
      className="overlay-backdrop"
      onClick={(e) => {
        if (e.target === e.currentTarget) onClose();
      }}
    >
      <div ref={dialogRef} role="dialog" aria-modal="true" aria-labelledby="help-title" className="overlay" tabIndex={-1}>
        <div className="overlay-head">
          <h2 id="help-title">Keyboard shortcuts</h2>
          <button ref={closeRef} type="button" className="button button-quiet" onClick={onClose}>
            Close
          </button>
        </div>
        {groups.map((g) => (
          <section key={g.namespace} aria-label={g.title}>
            <h3>{g.title}</h3>
            <table className="shortcut-table">
              <tbody>
                {g.items.map(({ id, shortcut }) => (
                  <tr key={id}>
                    <td className="shortcut-keys">
                      {shortcut.pointer && <kbd className="shortcut-pointer">{shortcut.pointer}</kbd>}
                      {shortcut.pointer && shortcut.keys.length > 0 && <span className="shortcut-or"> or </span>}
                      {shortcut.keys.map((k, i) => (
                        <span key={k}>
                          {i > 0 && <span className="shortcut-or"> or </span>}
                          <kbd>{formatKey(k)}</kbd>
                        </span>
                      ))}
                    </td>
                    <td>{shortcut.description}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          </section>
        ))}
      </div>
    </div>
  );
}
