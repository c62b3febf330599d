// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from "vitest";
import {
  actionFor,
  bindKeymap,
  describeAction,
  formatKey,
  groupedShortcuts,
  isTypingTarget,
  keymap,
  matches,
  parseCombo,
} from "./keymap";

const key = (k: string, mods: Partial<Record<"shiftKey" | "ctrlKey" | "altKey" | "metaKey", boolean>> = {}) => ({
  key: k,
  shiftKey: false,
  ctrlKey: false,
  altKey: false,
  metaKey: false,
  ...mods,
});

describe("parseCombo", () => {
  it.each([
    ["d", { key: "d", shift: false, ctrl: false, alt: false, meta: false }],
    ["shift+d", { key: "d", shift: true, ctrl: false, alt: false, meta: false }],
    ["ctrl+shift+Z", { key: "z", shift: true, ctrl: true, alt: false, meta: false }],
    ["Home", { key: "Home", shift: false, ctrl: false, alt: false, meta: false }],
    ["+", { key: "+", shift: false, ctrl: false, alt: false, meta: false }],
    ["ctrl++", { key: "+", shift: false, ctrl: true, alt: false, meta: false }],
  ])("%s", (spec, combo) => {
    expect(parseCombo(spec)).toEqual(combo);
  });

  it("rejects unknown modifiers", () => {
    expect(() => parseCombo("hyper+d")).toThrow(/hyper/);
  });
});

describe("matches", () => {
  it.each([
    [key("d"), "d", true],
    [key("D", { shiftKey: true }), "d", false],
    [key("D", { shiftKey: true }), "shift+d", true],
    [key("d"), "shift+d", false],
    [key("D"), "d", true], // caps lock
    [key(">", { shiftKey: true }), ">", true],
    [key("?", { shiftKey: true }), "?", true],
    [key("."), ".", true],
    [key("d", { ctrlKey: true }), "d", false],
    [key("Home"), "Home", true],
    [key("Home", { shiftKey: true }), "Home", false],
    [key("z", { ctrlKey: true, shiftKey: true }), "ctrl+shift+z", true],
  ])("%o vs %s → %s", (event, spec, expected) => {
    expect(matches(event, spec)).toBe(expected);
  });
});

describe("actionFor (video navigation map)", () => {
  it.each([
    [key("d"), "video:next-frame"],
    [key("."), "video:next-frame"],
    [key("a"), "video:prev-frame"],
    [key(","), "video:prev-frame"],
    [key("D", { shiftKey: true }), "video:forward-5"],
    [key(">", { shiftKey: true }), "video:forward-5"],
    [key("A", { shiftKey: true }), "video:back-5"],
    [key("<", { shiftKey: true }), "video:back-5"],
    [key("Home"), "video:first-frame"],
    [key("End"), "video:last-frame"],
    [key("?", { shiftKey: true }), "app:help"],
    [key("x"), undefined],
  ])("%o → %s", (event, id) => {
    expect(actionFor(event, keymap)).toBe(id);
  });

  // The namespaces each page binds together: within a page no key may mean two things.
  const PAGES = [
    ["video", "queries", "zoom", "app"], // the admin's video page
    ["phase1", "app"], // the crowd worker's labelling page
    ["video", "refine", "app"], // the refiner's player and the review page
  ];
  it.each(PAGES)("binds no key to two actions on one page (%s, …)", (...namespaces: string[]) => {
    const seen = new Map<string, string>();
    for (const [id, s] of Object.entries(keymap)) {
      if (!namespaces.includes(id.split(":")[0] ?? "")) continue;
      for (const k of s.keys) {
        const norm = JSON.stringify(parseCombo(k));
        expect(seen.get(norm), `${k} of ${id}`).toBeUndefined();
        seen.set(norm, id);
      }
    }
  });

  it("every namespace is bound by some page", () => {
    const bound = new Set(PAGES.flat());
    for (const id of Object.keys(keymap)) expect(bound.has(id.split(":")[0] ?? ""), id).toBe(true);
  });
});

describe("formatting", () => {
  it("formatKey", () => {
    expect(formatKey("shift+d")).toBe("Shift+D");
    expect(formatKey(".")).toBe(".");
    expect(formatKey("Home")).toBe("Home");
    expect(formatKey("Escape")).toBe("Esc");
  });
  it("describeAction", () => {
    expect(describeAction("video:next-frame")).toBe("Next frame (D or .)");
  });
  it("groups by namespace in declaration order", () => {
    const groups = groupedShortcuts();
    // Declaration order of the namespaces, whatever features add theirs.
    const declared = [...new Set(Object.keys(keymap).map((id) => id.split(":")[0]))];
    expect(groups.map((g) => g.namespace)).toEqual(declared);
    expect(groups[0]?.namespace).toBe("video");
    expect(groups.at(-1)?.namespace).toBe("app");
    expect(groups[0]?.title).toBe("Video");
    expect(groups[0]?.items[0]?.id).toBe("video:next-frame");
  });
});

describe("bindKeymap", () => {
  let unbind: (() => void) | undefined;
  afterEach(() => {
    unbind?.();
    document.body.innerHTML = "";
  });

  const press = (target: EventTarget, k: string, init: KeyboardEventInit = {}) => {
    const e = new KeyboardEvent("keydown", { key: k, bubbles: true, cancelable: true, ...init });
    target.dispatchEvent(e);
    return e;
  };

  it("calls the handler and prevents the default", () => {
    const next = vi.fn();
    unbind = bindKeymap(window, () => ({ "video:next-frame": next }), keymap);
    const e = press(document.body, "d");
    expect(next).toHaveBeenCalledTimes(1);
    expect(e.defaultPrevented).toBe(true);
  });

  it("gives a key shared by two pages to the action this page handles", () => {
    const nudge = vi.fn();
    unbind = bindKeymap(window, () => ({ "refine:nudge-left": nudge }), keymap);
    // ArrowLeft is also phase 1's "previous frame", declared earlier in the map.
    expect(press(document.body, "ArrowLeft").defaultPrevented).toBe(true);
    expect(nudge).toHaveBeenCalledTimes(1);
    press(document.body, "ArrowLeft", { shiftKey: true });
    expect(nudge).toHaveBeenCalledTimes(1); // Shift+ArrowLeft is the 5 px nudge, not handled here
  });

  it("leaves unhandled keys alone", () => {
    unbind = bindKeymap(window, () => ({}), keymap);
    expect(press(document.body, "d").defaultPrevented).toBe(false);
  });

  it("ignores keys typed into text fields but not on sliders", () => {
    const next = vi.fn();
    unbind = bindKeymap(window, () => ({ "video:next-frame": next }), keymap);
    document.body.innerHTML = `
      <input type="text" id="t"><input type="number" id="n"><textarea id="ta"></textarea>
      <input type="range" id="r"><button id="b">x</button><div contenteditable="true" id="ce"></div>`;
    for (const id of ["t", "n", "ta"]) press(document.getElementById(id) as HTMLElement, "d");
    expect(next).not.toHaveBeenCalled();
    press(document.getElementById("r") as HTMLElement, "d");
    press(document.getElementById("b") as HTMLElement, "d");
    expect(next).toHaveBeenCalledTimes(2);
  });

  it("reads the latest handlers on each key press", () => {
    let current = vi.fn();
    unbind = bindKeymap(window, () => ({ "video:next-frame": current }), keymap);
    const first = current;
    current = vi.fn();
    press(document.body, "d");
    expect(first).not.toHaveBeenCalled();
    expect(current).toHaveBeenCalledTimes(1);
  });

  it("stops after unbind", () => {
    const next = vi.fn();
    unbind = bindKeymap(window, () => ({ "video:next-frame": next }), keymap);
    unbind();
    press(document.body, "d");
    expect(next).not.toHaveBeenCalled();
  });
});

describe("isTypingTarget", () => {
  it("is false for non-elements", () => {
    expect(isTypingTarget(null)).toBe(false);
    expect(isTypingTarget(window)).toBe(false);
  });
});
