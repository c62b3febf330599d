import { useEffect, useRef } from "react";
import { bindKeymap, keymap, type ActionId } from "../keymap";

type Phase1Action = Extract<ActionId, `phase1:${string}` | `app:${string}`>;
export type Phase1Handlers = Partial<Record<Phase1Action, (event: KeyboardEvent) => void>>;

/** The labelling page's part of the keymap: its own namespace plus the general keys. */
export const phase1Keymap = Object.fromEntries(
  Object.entries(keymap).filter(([id]) => id.startsWith("phase1:") || id.startsWith("app:")),
) as Pick<typeof keymap, Phase1Action>;

function isActivatable(target: EventTarget | null): boolean {
  return (
    typeof HTMLElement !== "undefined" &&
    target instanceof HTMLElement &&
    (target instanceof HTMLButtonElement || target instanceof HTMLAnchorElement || target.getAttribute("role") === "button")
  );
}

/**
 * Bind the phase-1 shortcuts to window while mounted. Enter on a focused button or link keeps
 * its usual meaning (pressing that button), so the keyboard never fights the focus.
 */
export function usePhase1Keys(handlers: Phase1Handlers, enabled = true): void {
  const ref = useRef(handlers);
  useEffect(() => {
    ref.current = handlers;
  });
  useEffect(() => {
    if (!enabled) return;
    let target: EventTarget | null = null;
    const track = (e: Event) => {
      target = e.target;
    };
    window.addEventListener("keydown", track, { capture: true });
    const unbind = bindKeymap(
      window,
      () => {
        const h = ref.current;
        if (isActivatable(target)) {
          const { "phase1:next": _n, ...rest } = h;
          return rest;
        }
        return h;
      },
      phase1Keymap,
    );
    return () => {
      window.removeEventListener("keydown", track, { capture: true });
      unbind();
    };
  }, [enabled]);
}
