// @vitest-environment jsdom
import { cleanup, render, screen, within } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import { keymap } from "../keymap";
import { HelpOverlay } from "./HelpOverlay";

afterEach(cleanup);

describe("HelpOverlay", () => {
  it("lists every shortcut of the keymap", () => {
    render(<HelpOverlay onClose={vi.fn()} />);
    const dialog = screen.getByRole("dialog", { name: "Keyboard shortcuts" });
    for (const s of Object.values(keymap)) {
      // (Pages with their own namespaces may describe a shortcut alike, e.g. zooming.)
      expect(within(dialog).getAllByText(s.description).length).toBeGreaterThan(0);
    }
    const video = within(dialog).getByRole("region", { name: "Video" });
    expect(within(video).getByText("Shift+D")).toBeTruthy();
    expect(within(video).getByText("Home")).toBeTruthy();
  });

  it("can be limited to namespaces", () => {
    render(<HelpOverlay onClose={vi.fn()} namespaces={["app"]} />);
    expect(screen.queryByText("Next frame")).toBeNull();
    expect(screen.getByText(keymap["app:help"].description)).toBeTruthy();
  });
});

describe("HelpOverlay focus", () => {
  it("keeps Tab inside the dialog and gives the focus back on close", async () => {
    const { fireEvent } = await import("@testing-library/react");
    const opener = document.createElement("button");
    opener.textContent = "Shortcuts";
    document.body.appendChild(opener);
    opener.focus();
    const { unmount } = render(<HelpOverlay onClose={vi.fn()} />);
    const close = screen.getByRole("button", { name: "Close" });
    expect(document.activeElement).toBe(close);
    fireEvent.keyDown(document.activeElement ?? document.body, { key: "Tab" });
    expect(document.activeElement).toBe(close);
    fireEvent.keyDown(document.activeElement ?? document.body, { key: "Tab", shiftKey: true });
    expect(document.activeElement).toBe(close);
    unmount();
    expect(document.activeElement).toBe(opener);
    opener.remove();
  });
});
