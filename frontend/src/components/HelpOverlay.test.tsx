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
