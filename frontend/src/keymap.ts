/**
 * Keyboard shortcuts as data (STYLE rule 12). The binder, the help overlay and button tooltips
 * all read this one map; change a key here and every place follows.
 *
 * Key syntax: `KeyboardEvent.key` values, lower-case for letters, with optional `shift+`,
 * `ctrl+`, `alt+`, `meta+` prefixes, e.g. "d", "shift+d", ".", ">", "Home", "ctrl+z".
 * Printable symbols such as "?" or ">" match whatever modifiers the layout needs to type them.
 */

export interface Shortcut {
  keys: readonly string[];
  description: string;
  /** A mouse gesture that does the same, shown beside the keys ("Click", "Drag"). */
  pointer?: string;
}

export const keymap = {
  "video:next-frame": { keys: ["d", "."], description: "Next frame" },
  "video:prev-frame": { keys: ["a", ","], description: "Previous frame" },
  "video:forward-5": { keys: ["shift+d", ">"], description: "5 frames forward" },
  "video:back-5": { keys: ["shift+a", "<"], description: "5 frames back" },
  "video:first-frame": { keys: ["Home"], description: "First frame" },
  "video:last-frame": { keys: ["End"], description: "Last frame" },
  "queries:add": { keys: ["q"], description: "Add a query: click on the frame (Q again or Esc cancels)" },
  "queries:delete": { keys: ["Delete", "Backspace"], description: "Delete the selected query" },
  "queries:masks": { keys: ["m"], description: "Show / hide the mask overlay" },
  "queries:tracks": { keys: ["t"], description: "Show / hide the tracks" },
  "zoom:in": { keys: ["+", "="], description: "Zoom in (or scroll on the frame; drag to move it)" },
  "zoom:out": { keys: ["-"], description: "Zoom out" },
  "zoom:reset": { keys: ["0"], description: "Show the whole frame" },
  "zoom:loupe": { keys: ["l"], description: "Magnifier while placing a query on / off" },
  "phase1:next": { keys: ["Enter", "ArrowRight"], description: "Next frame (after you answered this one)" },
  "phase1:prev": { keys: ["ArrowLeft"], description: "Back to the previous frame (to check or change it)" },
  "phase1:hidden": { keys: ["h"], description: "The point is hidden in this frame (then next frame)" },
  "phase1:zoom-in": { keys: ["+", "="], description: "Zoom in (or scroll on the frame)" },
  "phase1:zoom-out": { keys: ["-"], description: "Zoom out" },
  "phase1:zoom-reset": { keys: ["0"], description: "Show the whole frame" },
  "phase1:loupe": { keys: ["l"], description: "Magnifier on / off" },
  "refine:play": { keys: [" "], description: "Play / pause at the video's frame rate" },
  "refine:place": { keys: [], pointer: "Click", description: "Put the point here (and mark it visible)" },
  "refine:pan": { keys: [], pointer: "Drag", description: "Move the zoomed frame (wheel: zoom at the pointer)" },
  "refine:nudge-left": { keys: ["ArrowLeft"], description: "Move the point 1 video pixel left" },
  "refine:nudge-right": { keys: ["ArrowRight"], description: "Move the point 1 video pixel right" },
  "refine:nudge-up": { keys: ["ArrowUp"], description: "Move the point 1 video pixel up" },
  "refine:nudge-down": { keys: ["ArrowDown"], description: "Move the point 1 video pixel down" },
  "refine:nudge-left-5": { keys: ["shift+ArrowLeft"], description: "Move the point 5 video pixels left" },
  "refine:nudge-right-5": { keys: ["shift+ArrowRight"], description: "Move the point 5 video pixels right" },
  "refine:nudge-up-5": { keys: ["shift+ArrowUp"], description: "Move the point 5 video pixels up" },
  "refine:nudge-down-5": { keys: ["shift+ArrowDown"], description: "Move the point 5 video pixels down" },
  "refine:toggle-hidden": { keys: ["h"], description: "Hidden / visible in this frame" },
  "refine:assist": { keys: ["f"], description: "Assist: propose the frames between the keyframes around this one (where the queue allows it)" },
  "refine:confirm": { keys: ["c"], description: "Confirm the proposed position in this frame as it is" },
  "refine:confirm-span": { keys: ["shift+c"], description: "Confirm every proposal between the keyframes around this frame" },
  "refine:next-check": { keys: ["n"], description: "Next frame to check: a proposal or a frame assist did not fill" },
  "refine:prev-check": { keys: ["shift+n"], description: "Previous frame to check" },
  "refine:undo": { keys: ["ctrl+z", "meta+z"], description: "Undo" },
  "refine:redo": { keys: ["ctrl+shift+z", "meta+shift+z", "ctrl+y"], description: "Redo" },
  "refine:loupe": { keys: ["z"], description: "Magnifier around the point on / off" },
  "refine:zoom-in": { keys: ["+", "="], description: "Zoom in (or scroll on the frame)" },
  "refine:zoom-out": { keys: ["-"], description: "Zoom out" },
  "refine:zoom-reset": { keys: ["0"], description: "Fit the whole frame" },
  "app:help": { keys: ["?"], description: "Show / hide keyboard shortcuts" },
  "app:close": { keys: ["Escape"], description: "Close dialog" },
} as const satisfies Record<string, Shortcut>;

export type Keymap = Record<string, Shortcut>;
export type ActionId = keyof typeof keymap;
export type Handlers = Partial<Record<ActionId, (event: KeyboardEvent) => void>>;

export const NAMESPACE_TITLES: Record<string, string> = {
  video: "Video",
  phase1: "Labelling",
  refine: "Refining the track",
  queries: "Query points (admin)",
  zoom: "Zoom",
  app: "General",
};

interface Combo {
  key: string;
  shift: boolean;
  ctrl: boolean;
  alt: boolean;
  meta: boolean;
}

const MODIFIERS = ["shift", "ctrl", "alt", "meta"] as const;

export function parseCombo(spec: string): Combo {
  // The last "+" that is not the final character separates modifiers from the key, so that
  // "+" and "shift++" name the plus key itself.
  const cut = spec.length > 1 ? spec.lastIndexOf("+", spec.length - 2) : -1;
  const key = cut < 0 ? spec : spec.slice(cut + 1);
  const mods = new Set(cut < 0 ? [] : spec.slice(0, cut).split("+").map((m) => m.toLowerCase()));
  for (const m of mods) {
    if (!(MODIFIERS as readonly string[]).includes(m)) throw new Error(`Unknown modifier "${m}" in "${spec}"`);
  }
  return {
    key: key.length === 1 ? key.toLowerCase() : key,
    shift: mods.has("shift"),
    ctrl: mods.has("ctrl"),
    alt: mods.has("alt"),
    meta: mods.has("meta"),
  };
}

type KeyLike = Pick<KeyboardEvent, "key" | "shiftKey" | "ctrlKey" | "altKey" | "metaKey">;

const isLetter = (k: string) => k.length === 1 && k.toLowerCase() !== k.toUpperCase();

export function matches(event: KeyLike, spec: string): boolean {
  const combo = parseCombo(spec);
  const key = event.key.length === 1 ? event.key.toLowerCase() : event.key;
  if (key !== combo.key) return false;
  if (event.ctrlKey !== combo.ctrl || event.altKey !== combo.alt || event.metaKey !== combo.meta) {
    return false;
  }
  // For symbols ("?", ">") Shift is part of typing them on many layouts, so it is not checked.
  const symbol = combo.key.length === 1 && !isLetter(combo.key) && combo.key !== " ";
  return symbol || event.shiftKey === combo.shift;
}

/**
 * The action bound to this key event, if any. `only` narrows the search to the actions a page
 * handles: different pages may give one key different actions (H is "hidden, next frame" in
 * phase 1 and "toggle hidden" in the refiner's player).
 */
export function actionFor<M extends Keymap>(
  event: KeyLike,
  map: M,
  only?: (id: keyof M) => boolean,
): keyof M | undefined {
  for (const id of Object.keys(map) as (keyof M & string)[]) {
    if (only && !only(id)) continue;
    const shortcut = map[id];
    if (shortcut?.keys.some((k) => matches(event, k))) return id;
  }
  return undefined;
}

const TEXT_INPUT_TYPES = new Set([
  "text", "search", "email", "password", "url", "tel", "number",
  "date", "datetime-local", "month", "time", "week",
]);

/** True while the user is typing: shortcuts must not steal those keys. */
export function isTypingTarget(target: EventTarget | null): boolean {
  if (typeof HTMLElement === "undefined" || !(target instanceof HTMLElement)) return false;
  if (target.isContentEditable) return true;
  if (target instanceof HTMLTextAreaElement || target instanceof HTMLSelectElement) return true;
  if (target instanceof HTMLInputElement) return TEXT_INPUT_TYPES.has(target.type);
  return false;
}

/**
 * Listen for the shortcuts of `map` on `target`; returns the unbind function. Only actions
 * with a handler are claimed (their default is prevented); everything else passes through.
 */
export function bindKeymap<M extends Keymap>(
  target: EventTarget,
  handlers: () => Partial<Record<keyof M, (event: KeyboardEvent) => void>>,
  map: M,
): () => void {
  const listener = (e: Event) => {
    const event = e as KeyboardEvent;
    if (event.defaultPrevented || event.isComposing || isTypingTarget(event.target)) return;
    const bound = handlers();
    const id = actionFor(event, map, (a) => bound[a] !== undefined);
    if (id === undefined) return;
    const handler = bound[id];
    if (!handler) return;
    event.preventDefault();
    handler(event);
  };
  target.addEventListener("keydown", listener);
  return () => {
    target.removeEventListener("keydown", listener);
  };
}

const KEY_NAMES: Record<string, string> = {
  " ": "Space",
  ArrowLeft: "←",
  ArrowRight: "→",
  ArrowUp: "↑",
  ArrowDown: "↓",
  Escape: "Esc",
};

/** Human label of one key spec: "shift+d" → "Shift+D". */
export function formatKey(spec: string): string {
  const c = parseCombo(spec);
  const parts: string[] = [];
  if (c.ctrl) parts.push("Ctrl");
  if (c.alt) parts.push("Alt");
  if (c.meta) parts.push("Meta");
  if (c.shift) parts.push("Shift");
  parts.push(KEY_NAMES[c.key] ?? (c.key.length === 1 ? c.key.toUpperCase() : c.key));
  return parts.join("+");
}

/** "Next frame (D or .)", for button titles. */
export function describeAction(id: ActionId): string {
  const s: Shortcut = keymap[id];
  const ways = [...(s.pointer ? [s.pointer] : []), ...s.keys.map(formatKey)];
  return ways.length > 0 ? `${s.description} (${ways.join(" or ")})` : s.description;
}

/** Keymap entries grouped by namespace, in declaration order, for the help overlay. */
export function groupedShortcuts(map: Keymap = keymap): { namespace: string; title: string; items: { id: string; shortcut: Shortcut }[] }[] {
  const groups = new Map<string, { id: string; shortcut: Shortcut }[]>();
  for (const [id, shortcut] of Object.entries(map)) {
    const ns = id.split(":")[0] ?? id;
    const list = groups.get(ns) ?? [];
    list.push({ id, shortcut });
    groups.set(ns, list);
  }
  return [...groups].map(([namespace, items]) => ({
    namespace,
    title: NAMESPACE_TITLES[namespace] ?? namespace,
    items,
  }));
}
