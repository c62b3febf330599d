import { useEffect, useRef } from "react";
import { bindKeymap, keymap, type Handlers } from "../keymap";

/**
 * Bind shortcuts from the app keymap to window for the lifetime of the component. The latest
 * `handlers` are read on each key press, so callers may pass a fresh object every render.
 */
export function useKeymap(handlers: Handlers, enabled = true): void {
  const ref = useRef(handlers);
  useEffect(() => {
    ref.current = handlers;
  });
  useEffect(() => {
    if (!enabled) return;
    return bindKeymap(window, () => ref.current, keymap);
  }, [enabled]);
}
