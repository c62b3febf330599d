// @vitest-environment jsdom
import { cleanup, render, screen, within } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import type { SamplingResult, VideoObject } from "../../api/queriesApi";
import { SamplingReport } from "./SamplingReport";

afterEach(cleanup);

const objects: VideoObject[] = [
  { id: 31, label: 1, name: "dog", is_moving: true, max_centroid_shift: 40, first_frame: 0, last_frame: 80, frames_present: 60, color: "#37ff6c" },
  { id: 32, label: 2, name: "ball", is_moving: true, max_centroid_shift: 90, first_frame: 10, last_frame: 95, frames_present: 86, color: "#a837ff" },
];

const result: SamplingResult = {
  run_id: 4,
  created: 19,
  removed: 7,
  kept_labelled: 2,
  skipped_duplicates: 1,
  report: {
    query_frames: [0, 24, 48],
    counts: [{ object_id: 1, frame: 0, area: 6440, p: 1, gradient: 1, random: 1 }],
    skipped: [
      { object_id: 2, frame: 0, reason: "absent" },
      { object_id: 1, frame: 48, reason: "no_interior" },
    ],
    shortfalls: [{ object_id: 1, frame: 24, kind: "gradient", wanted: 3, got: 1 }],
    background_allowed: 3,
    background_target: 3,
  },
};

describe("SamplingReport", () => {
  it("shows created / removed / kept, skipped objects and shortfalls in words, naming objects by label", () => {
    render(<SamplingReport result={result} objects={objects} />);
    const report = screen.getByRole("region", { name: "Sampling report" });
    expect(within(report).getAllByRole("definition").map((d) => d.textContent)).toEqual(["19", "7", "2", "1"]);
    expect(report.textContent).toContain("Query frames: 0, 24, 48");
    const skipped = within(report).getByRole("list", { name: "Skipped objects" });
    expect(within(skipped).getAllByRole("listitem").map((li) => li.textContent)).toEqual([
      "ball at frame 0: absent",
      "dog at frame 48: too small to have an interior",
    ]);
    const short = within(report).getByRole("list", { name: "Shortfalls" });
    expect(short.textContent).toBe("dog at frame 24: gradient 1 of 3 (too few interior pixels above τ)");
    expect(within(report).getByRole("table", { name: "Points per object and query frame" }).textContent).toContain("6,440");
  });
});
