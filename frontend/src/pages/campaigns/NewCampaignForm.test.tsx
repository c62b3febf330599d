// @vitest-environment jsdom
import { QueryClientProvider } from "@tanstack/react-query";
import { cleanup, render, screen, waitFor, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { MemoryRouter } from "react-router";
import { afterEach, describe, expect, it, vi } from "vitest";
import { createQueryClient } from "../../api/queryClient";
import { NewCampaignForm } from "./NewCampaignForm";

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

const json = (status: number, body: unknown) =>
  new Response(JSON.stringify(body), { status, headers: { "Content-Type": "application/json" } });

const VIDEO = {
  id: 5,
  dataset_id: 1,
  name: "clip",
  width: 640,
  height: 360,
  fps: 30,
  num_frames: 12,
  sha256: "0",
  source_kind: "frames",
  created_at: "2026-12-16T00:00:00Z",
};

/** The form against a fake backend: one dataset with one video, no gold; the POST's body kept. */
function renderForm() {
  const posted: unknown[] = [];
  vi.stubGlobal(
    "fetch",
    vi.fn((url: string, init?: RequestInit) => {
      if (url === "/api/campaigns" && init?.method === "POST") {
        posted.push(JSON.parse(init.body as string));
        return Promise.resolve(json(422, { error: "invalid_input", detail: "stop here" }));
      }
      if (url === "/api/datasets") return Promise.resolve(json(200, [{ id: 1, name: "street", created_at: VIDEO.created_at, video_count: 1 }]));
      if (url === "/api/datasets/1/videos") return Promise.resolve(json(200, [VIDEO]));
      return Promise.resolve(json(200, []));
    }),
  );
  render(
    <QueryClientProvider client={createQueryClient(vi.fn())}>
      <MemoryRouter>
        <NewCampaignForm />
      </MemoryRouter>
    </QueryClientProvider>,
  );
  return posted;
}

describe("NewCampaignForm", () => {
  it("sends the crowd rules the admin set: platform ids, first-answer deadline, minimum time per frame", async () => {
    const posted = renderForm();
    const user = userEvent.setup();
    await user.type(screen.getByLabelText("Name"), "street-batch-1");
    await user.click(await screen.findByRole("checkbox", { name: /^clip/ }));
    const rules = screen.getByRole("group", { name: "Crowd rules" });
    const first = within(rules).getByLabelText<HTMLInputElement>(/^First answer within \(minutes\)/);
    const minimum = within(rules).getByLabelText<HTMLInputElement>(/^Minimum seconds per frame/);
    const ids = within(rules).getByRole("checkbox", { name: /Require the platform's assignment/ });
    expect([first.value, minimum.value, (ids as HTMLInputElement).checked]).toEqual(["5", "0", false]);
    await user.clear(first);
    await user.type(first, "2.5");
    await user.clear(minimum);
    await user.type(minimum, "1.5");
    await user.click(ids);
    await user.click(screen.getByRole("button", { name: "Create campaign (1 video)" }));
    await waitFor(() => expect(posted).toHaveLength(1));
    expect(posted[0]).toMatchObject({
      name: "street-batch-1",
      video_ids: [5],
      require_platform_ids: true,
      first_answer_seconds: 150,
      min_seconds_per_frame: 1.5,
    });
  });

  it("sends the defaults when the rules are left alone", async () => {
    const posted = renderForm();
    const user = userEvent.setup();
    await user.type(screen.getByLabelText("Name"), "defaults");
    await user.click(await screen.findByRole("checkbox", { name: /^clip/ }));
    await user.click(screen.getByRole("button", { name: "Create campaign (1 video)" }));
    await waitFor(() => expect(posted).toHaveLength(1));
    expect(posted[0]).toMatchObject({ require_platform_ids: false, first_answer_seconds: 300, min_seconds_per_frame: 0 });
  });
});
