// @vitest-environment jsdom
import { QueryClientProvider } from "@tanstack/react-query";
import { cleanup, render, screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { createQueryClient } from "../../api/queryClient";
import type { Dataset } from "../../api/types";
import { ExportPanel } from "./ExportPanel";

const dataset: Dataset = { id: 4, name: "demo", created_at: "2026-01-01T00:00:00Z", video_count: 2 };

/** A streamed answer the test feeds chunk by chunk; an abort of the request errors it, as fetch does. */
function controllableFetch(headers: Record<string, string>) {
  let controller!: ReadableStreamDefaultController<Uint8Array>;
  const body = new ReadableStream<Uint8Array>({
    start(c) {
      controller = c;
    },
  });
  const fetchFn = vi.fn((_url: string, init?: RequestInit) => {
    init?.signal?.addEventListener("abort", () => controller.error(new DOMException("aborted", "AbortError")));
    return Promise.resolve(new Response(body, { status: 200, headers }));
  });
  vi.stubGlobal("fetch", fetchFn);
  return {
    fetchFn,
    push: (n: number) => controller.enqueue(new Uint8Array(n)),
    end: () => controller.close(),
  };
}

let saved: { href: string; download: string }[] = [];

beforeEach(() => {
  saved = [];
  vi.stubGlobal("URL", Object.assign(URL, { createObjectURL: vi.fn(() => "blob:test/1"), revokeObjectURL: vi.fn() }));
  vi.spyOn(HTMLAnchorElement.prototype, "click").mockImplementation(function (this: HTMLAnchorElement) {
    saved.push({ href: this.href, download: this.download });
  });
});

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

function renderPanel() {
  const onUnauthorized = vi.fn();
  render(
    <QueryClientProvider client={createQueryClient(onUnauthorized)}>
      <ExportPanel dataset={dataset} />
    </QueryClientProvider>,
  );
  return { onUnauthorized };
}

describe("ExportPanel", () => {
  it("streams the export with bytes received, then saves it under the server's name", async () => {
    const stream = controllableFetch({
      "Content-Type": "application/zip",
      "Content-Disposition": `attachment; filename="demo_itto.zip"; filename*=UTF-8''demo_itto.zip`,
      "X-Tracklabel-Tracks": "3",
      "X-Tracklabel-Skipped-Tracks": "1",
    });
    renderPanel();
    const user = userEvent.setup();
    await user.selectOptions(screen.getByLabelText("Revision per track"), "phase1");
    await user.click(screen.getByRole("button", { name: "Download" }));

    expect(stream.fetchFn.mock.calls[0]?.[0]).toBe("/api/datasets/4/export?format=itto&revision=phase1");
    const progress = await screen.findByText(/received/);
    expect(progress.closest("[role=status]")?.textContent).toMatch(/0 B received · 3 tracks · demo_itto\.zip/);
    expect(screen.getByRole("progressbar", { name: "Export progress" }).hasAttribute("value")).toBe(false);
    expect(screen.getByRole("button", { name: "Downloading…" })).toHaveProperty("disabled", true);

    // Throttled, but the count goes out when the interval is over even if nothing else arrives.
    stream.push(1024 * 1024 + 512 * 1024);
    expect(await screen.findByText("1.5 MB")).toBeTruthy();

    stream.push(512 * 1024);
    stream.end();
    const done = await screen.findByText(/Saved/);
    const status = done.closest("[role=status]") as HTMLElement;
    expect(status.textContent).toContain("Saved demo_itto.zip (2.0 MB).");
    expect(within(status).getByText("3 tracks, 1 skipped")).toBeTruthy();
    expect(status.textContent).toContain("export.json in the zip lists them");
    expect(saved).toEqual([{ href: "blob:test/1", download: "demo_itto.zip" }]);
    expect(screen.queryByRole("progressbar")).toBeNull();
  });

  it("shows the server's error detail", async () => {
    vi.stubGlobal(
      "fetch",
      vi.fn(() =>
        Promise.resolve(
          new Response(JSON.stringify({ error: "not_found", detail: "dataset 4 does not exist" }), {
            status: 404,
            headers: { "Content-Type": "application/json" },
          }),
        ),
      ),
    );
    renderPanel();
    await userEvent.setup().click(screen.getByRole("button", { name: "Download" }));
    expect((await screen.findByRole("alert")).textContent).toBe("Export failed: dataset 4 does not exist");
    expect(saved).toEqual([]);
  });

  it("cancels a running download without saving or showing an error", async () => {
    controllableFetch({ "X-Tracklabel-Tracks": "2" });
    renderPanel();
    const user = userEvent.setup();
    await user.click(screen.getByRole("button", { name: "Download" }));
    await screen.findByText(/received/);
    await user.click(screen.getByRole("button", { name: "Cancel" }));
    expect(await screen.findByText("Download cancelled; nothing was saved.")).toBeTruthy();
    expect(screen.queryByRole("alert")).toBeNull();
    expect(saved).toEqual([]);
  });

  it("shows the CLI command for the chosen format and policy", async () => {
    renderPanel();
    const user = userEvent.setup();
    const command = screen.getByLabelText("Equivalent command");
    expect(command.textContent).toBe("tracklabel export demo demo_itto --format itto --revision accepted");
    await user.selectOptions(screen.getByLabelText("Format"), "csv");
    expect(command.textContent).toBe("tracklabel export demo demo.csv --format csv --revision accepted");
  });

  it("leaves unconfirmed assist proposals out when asked, in the download and the CLI command", async () => {
    const stream = controllableFetch({ "X-Tracklabel-Tracks": "2" });
    renderPanel();
    const user = userEvent.setup();
    const box = screen.getByRole("checkbox", { name: "Leave out unconfirmed assist proposals" });
    expect(box).toHaveProperty("checked", false);
    await user.click(box);
    const command = screen.getByLabelText("Equivalent command");
    expect(command.textContent).toBe("tracklabel export demo demo_itto --format itto --revision accepted --unconfirmed omit");
    await user.click(screen.getByRole("button", { name: "Download" }));
    expect(stream.fetchFn.mock.calls[0]?.[0]).toBe("/api/datasets/4/export?format=itto&revision=accepted&unconfirmed=omit");
  });

  it("sends a 401 through the app's error policy", async () => {
    vi.stubGlobal(
      "fetch",
      vi.fn(() => Promise.resolve(new Response(JSON.stringify({ error: "unauthorized", detail: "Please log in." }), { status: 401 }))),
    );
    const { onUnauthorized } = renderPanel();
    await userEvent.setup().click(screen.getByRole("button", { name: "Download" }));
    await screen.findByRole("alert");
    expect(onUnauthorized).toHaveBeenCalled();
  });
});
