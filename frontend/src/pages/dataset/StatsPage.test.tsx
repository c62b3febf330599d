// @vitest-environment jsdom
import { QueryClientProvider } from "@tanstack/react-query";
import { cleanup, render, screen, within } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { RouterProvider, createMemoryRouter } from "react-router";
import { afterEach, describe, expect, it, vi } from "vitest";
import type { DatasetStats, Stats } from "../../api/datasetsApi";
import { createQueryClient } from "../../api/queryClient";
import { StatsPage } from "./StatsPage";

const LABELS = ["[0,0.5)", "[0.5,1.5)", "[1.5,5)", "[5,100]"];

function stats(overrides: Partial<Stats> = {}): Stats {
  return {
    num_videos: 1,
    num_tracks: 4,
    total_frames: 24,
    mean_track_duration: 24,
    static_share: 50,
    reappearance_mean: 0.25,
    occlusion_rate_mean: 12.5,
    objects_per_video: 2,
    objects_source: "masks",
    motion_buckets: { "[0,0.5)": 50, "[0.5,1.5)": 25, "[1.5,5)": 25, "[5,100]": 0 },
    frame_to_start: { normalised_mean: 14.1, normalised_std: 12.4, pixels_mean: 28.2, pixels_std: 24.9 },
    frame_to_frame: { normalised_mean: 1.17, normalised_std: 1.03, pixels_mean: 2.33, pixels_std: 2.05 },
    bor: { videos: 1, video_mean: 0.0924, video_std: 0, object_mean: 0.169, object_std: 0 },
    tracks_per_kind: { random: 1, gradient: 3 },
    errors: [],
    ...overrides,
  };
}

function report(overall: Stats, skipped = 0): DatasetStats {
  return {
    dataset: { id: 5, name: "demo" },
    revision_policy: "accepted",
    unconfirmed: "keep",
    skipped_tracks: skipped,
    motion_bucket_labels: LABELS,
    definitions: { static_share: "% of tracks that barely move", bor: "box overlap" },
    overall,
    provenance_frames: { human: 96, confirmed: 0, unconfirmed: 0 },
    videos: [
      {
        video_id: 9,
        name: "clip",
        num_frames: 24,
        width: 160,
        height: 120,
        has_masks: true,
        skipped_tracks: skipped,
        stats: overall,
        provenance_frames: { human: 96, confirmed: 0, unconfirmed: 0 },
      },
    ],
  };
}

function renderStats(body: DatasetStats, path = "/datasets/5/stats") {
  const fetchFn = vi.fn((url: string) => {
    const json = url.startsWith("/api/datasets/5/stats")
      ? body
      : { id: 5, name: "demo", created_at: "2026-01-01T00:00:00Z", video_count: 1 };
    return Promise.resolve(new Response(JSON.stringify(json), { status: 200, headers: { "Content-Type": "application/json" } }));
  });
  vi.stubGlobal("fetch", fetchFn);
  const router = createMemoryRouter([{ path: "/datasets/:datasetId/stats", element: <StatsPage /> }], {
    initialEntries: [path],
  });
  render(
    <QueryClientProvider client={createQueryClient(vi.fn())}>
      <RouterProvider router={router} />
    </QueryClientProvider>,
  );
  return { fetchFn, router };
}

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

describe("StatsPage", () => {
  it("shows Table 1, the motion chart with its numbers, and the definitions as descriptions", async () => {
    renderStats(report(stats()));
    const overview = await screen.findByRole("table", { name: "Dataset statistics (Table 1)" });
    expect(within(overview).getByText("50.0%")).toBeTruthy();
    expect(within(overview).getByText("0.25")).toBeTruthy();
    expect(within(overview).getByText("Static points").getAttribute("aria-describedby")).toBeTruthy();
    expect(screen.getByRole("tooltip", { hidden: true, name: "% of tracks that barely move" })).toBeTruthy();

    const chart = screen.getByRole("img", { name: /^Share of tracks per motion bucket/ });
    expect(chart.getAttribute("aria-label")).toContain("[0,0.5) 50.0%, [0.5,1.5) 25.0%, [1.5,5) 25.0%, [5,100] 0.0%");
    const heights = Array.from(chart.querySelectorAll("g.bar rect")).map((r) => Number(r.getAttribute("height")));
    expect(heights[0]).toBeCloseTo(2 * (heights[1] ?? 0), 6);
    expect(heights[3]).toBe(0);
    const motion = screen.getByRole("table", { name: "Motion breakdown (Table 6)" });
    expect(within(motion).getAllByRole("row")).toHaveLength(1 + LABELS.length);

    // Kinds in the export's order, whatever order the JSON has.
    const kinds = screen.getByRole("img", { name: /^Tracks per query kind/ });
    expect(kinds.getAttribute("aria-label")).toBe("Tracks per query kind: gradient 3, random 1");
    expect(screen.getByRole("table", { name: "Object complexity (Table 2)" }).textContent).toContain("0.09");
  });

  it("splits the frames by provenance and can leave unconfirmed proposals out", async () => {
    const body = { ...report(stats()), provenance_frames: { human: 90, confirmed: 4, unconfirmed: 2 } };
    const { fetchFn, router } = renderStats(body);
    const line = await screen.findByLabelText("Frames by provenance");
    expect(line.textContent).toBe("Frames: 90 human frames, 4 confirmed assist proposals, 2 unconfirmed assist proposals.");
    await userEvent.setup().click(screen.getByRole("checkbox", { name: "Leave out unconfirmed assist proposals" }));
    expect(router.state.location.search).toBe("?unconfirmed=omit");
    await vi.waitFor(() => {
      expect(fetchFn.mock.calls.map((c) => c[0])).toContain("/api/datasets/5/stats?revision=accepted&unconfirmed=omit");
    });
  });

  it("explains an empty policy and offers the default", async () => {
    const empty = stats({
      num_tracks: 0,
      static_share: null,
      motion_buckets: Object.fromEntries(LABELS.map((l) => [l, null])),
      frame_to_start: null,
      frame_to_frame: null,
      tracks_per_kind: {},
    });
    const { fetchFn } = renderStats(report(empty, 7), "/datasets/5/stats?revision=phase3");
    const region = await screen.findByRole("region", { name: "No tracks to measure yet" });
    expect(region.textContent).toContain("None of the 7 tracks has a phase-3 revision yet");
    expect(fetchFn.mock.calls.some(([u]) => u === "/api/datasets/5/stats?revision=phase3")).toBe(true);
    expect(screen.queryByRole("img", { name: /motion bucket/ })).toBeNull();
    expect(screen.queryByRole("table", { name: "Displacement (Table 7)" })).toBeNull();

    await userEvent.setup().click(within(region).getByRole("link", { name: /accepted, else newest/ }));
    expect(screen.getByLabelText<HTMLSelectElement>("Revision per track").value).toBe("accepted");
  });

  it("says when a dataset has no query points yet", async () => {
    renderStats(report(stats({ num_tracks: 0, motion_buckets: {}, tracks_per_kind: {} }), 0));
    expect((await screen.findByRole("region", { name: "No tracks to measure yet" })).textContent).toContain(
      "no query points yet",
    );
  });
});
