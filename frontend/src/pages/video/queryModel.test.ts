import { describe, expect, it } from "vitest";
import type { QueryPoint, VideoObject } from "../../api/queriesApi";
import {
  BOX_DEFAULTS,
  PAPER_DEFAULTS,
  SAMPLING_PRESETS,
  countByObjectAndKind,
  framesWithBoxes,
  nearestFrameWithBoxes,
  parseBoxForm,
  parseNumberList,
  parseSamplingForm,
  queryFrames,
  skipReason,
  toMarkers,
} from "./queryModel";

const obj = (id: number, label: number, moving = true): VideoObject => ({
  id,
  label,
  name: `object ${String(label)}`,
  is_moving: moving,
  max_centroid_shift: 10,
  first_frame: 0,
  last_frame: 9,
  frames_present: 10,
  color: `#00000${String(label)}`,
});

let nextId = 1;
const q = (kind: QueryPoint["kind"], objectId: number | null, frame = 0): QueryPoint => ({
  id: nextId++,
  video_id: 1,
  track_id: nextId,
  kind,
  origin: kind === "manual" ? "manual" : "algorithmic",
  object_id: objectId,
  object_label: objectId === null ? null : objectId * 10,
  frame,
  x: 10.5,
  y: 20.5,
  bbox: null,
  labelled: false,
});

describe("countByObjectAndKind", () => {
  it("counts per object and kind, every object listed, 'No object' last, with totals", () => {
    const objects = [obj(12, 2), obj(11, 1), obj(13, 3, false)];
    const queries = [q("background", null), q("gradient", 11), q("random", 11), q("gradient", 12), q("manual", null), q("background", 13)];
    const { rows, totals } = countByObjectAndKind(queries, objects);
    expect(rows.map((r) => [r.name, r.counts.gradient, r.counts.random, r.counts.background, r.counts.manual, r.total])).toEqual([
      ["object 1", 1, 1, 0, 0, 2],
      ["object 2", 1, 0, 0, 0, 1],
      ["object 3", 0, 0, 1, 0, 1],
      ["No object", 0, 0, 1, 1, 2],
    ]);
    expect(rows[2]?.moving).toBe(false);
    expect([totals.total, totals.counts.gradient, totals.counts.background]).toEqual([6, 2, 2]);
  });

  it("names an object that is gone from the masks by its label", () => {
    const { rows } = countByObjectAndKind([q("random", 7)], []);
    expect(rows.map((r) => r.name)).toEqual(["object 70"]);
  });

  it("has no rows without queries or objects", () => {
    expect(countByObjectAndKind([], []).rows).toEqual([]);
  });
});

describe("queryFrames and markers", () => {
  it("lists query frames with counts", () => {
    expect(queryFrames([q("random", null, 24), q("random", null, 0), q("random", null, 24)])).toEqual([
      { frame: 0, count: 1 },
      { frame: 24, count: 2 },
    ]);
  });

  it("gives a marker its object's colour", () => {
    const [m, none] = toMarkers([q("gradient", 11), q("background", null)], [obj(11, 1)]);
    expect(m?.objectColor).toBe("#000001");
    expect(none?.objectColor).toBeNull();
  });
});

describe("parseSamplingForm", () => {
  it("sends the paper's defaults as they are", () => {
    expect(parseSamplingForm(PAPER_DEFAULTS)).toEqual({
      ok: true,
      value: {
        seed: 0,
        every_k: null,
        fractions: [],
        points_per_area: 50,
        cap: null,
        sobel_threshold: 20,
        interior_margin: 10,
        background_max_share: 0.2,
        background_points: null,
      },
    });
  });

  it("reads the presets of the paper's datasets", () => {
    const lvos = SAMPLING_PRESETS.find((p) => p.name === "LVOS");
    const ego = SAMPLING_PRESETS.find((p) => p.name === "Ego4D");
    if (!lvos || !ego) throw new Error("presets missing");
    expect(parseSamplingForm(lvos.form)).toMatchObject({ ok: true, value: { every_k: 100, cap: 5 } });
    expect(parseSamplingForm(ego.form)).toMatchObject({ ok: true, value: { fractions: [0.25, 0.5, 0.75], cap: 10 } });
  });

  it.each([
    [{ seed: "-1" }, "Seed must be at least 0."],
    [{ seed: "1.5" }, "Seed must be a whole number."],
    [{ everyK: "0" }, "Every K frames must be at least 1."],
    [{ fractions: "0.5, 1" }, "Fractions must lie in [0, 1), e.g. 0.25, 0.5, 0.75."],
    [{ fractions: "half" }, '"half" is not a number.'],
    [{ backgroundMaxShare: "1" }, "Background share must be below 1."],
    [{ pointsPerArea: "" }, "Points per frame area must be a number."],
  ])("refuses %o: %s", (patch, error) => {
    expect(parseSamplingForm({ ...PAPER_DEFAULTS, ...patch })).toEqual({ ok: false, error });
  });
});

describe("parseBoxForm", () => {
  const fg = { kind: "foreground" as const, x0: 1, y0: 2, x1: 30, y1: 40 };
  const bg = { kind: "background" as const, x0: 50, y0: 0, x1: 60, y1: 10 };
  const moved = { kind: "foreground" as const, x0: 200, y0: 100, x1: 230, y1: 140 };
  const boxes = new Map([
    [24, [moved]],
    [0, [fg, bg]],
  ]);

  it("sends each query frame with its own boxes; no query frames typed = the frames with boxes", () => {
    expect(parseBoxForm(BOX_DEFAULTS, boxes, 48)).toEqual({
      ok: true,
      value: {
        n: 20,
        foreground_share: 0.8,
        seed: 0,
        query_frames: [0, 24],
        frame_boxes: [
          { frame: 0, foreground: [[1, 2, 30, 40]], background: [[50, 0, 60, 10]] },
          { frame: 24, foreground: [[200, 100, 230, 140]], background: [] },
        ],
      },
    });
  });

  it.each([
    ["0, 24, 40", "Query frame 40 has no foreground boxes of its own. Objects move: draw boxes there, or copy another frame's boxes and adjust them."],
    ["0", "Frame 24 has boxes but is not a query frame: add it to the query frames or remove its boxes."],
    ["48", "Query frame 48 is outside 0–47."],
  ])("query frames %s: %s", (queryFrames, error) => {
    expect(parseBoxForm({ ...BOX_DEFAULTS, queryFrames }, boxes, 48)).toEqual({ ok: false, error });
  });

  it("needs a foreground box on every query frame when foreground points are wanted", () => {
    const only = new Map([[0, [fg]], [5, [bg]]]);
    expect(parseBoxForm(BOX_DEFAULTS, only, 48)).toMatchObject({ ok: false, error: expect.stringContaining("Query frame 5 has no foreground boxes") as unknown });
    expect(parseBoxForm({ ...BOX_DEFAULTS, foregroundShare: "0" }, only, 48).ok).toBe(true);
  });

  it("with no boxes at all, background points anywhere need typed frames and share 0", () => {
    expect(parseBoxForm(BOX_DEFAULTS, new Map(), 48)).toEqual({ ok: false, error: "Draw boxes on a frame first (or give query frames)." });
    expect(parseBoxForm({ ...BOX_DEFAULTS, queryFrames: "3", foregroundShare: "0" }, new Map(), 48)).toEqual({
      ok: true,
      value: { n: 20, foreground_share: 0, seed: 0, query_frames: [3], frame_boxes: [] },
    });
  });

  it("lists the frames with boxes and finds the nearest one to copy from", () => {
    expect(framesWithBoxes(boxes)).toEqual([
      { frame: 0, count: 2 },
      { frame: 24, count: 1 },
    ]);
    expect(nearestFrameWithBoxes(boxes, 11)).toBe(0);
    expect(nearestFrameWithBoxes(boxes, 13)).toBe(24);
    expect(nearestFrameWithBoxes(boxes, 0)).toBe(24);
    expect(nearestFrameWithBoxes(new Map(), 3)).toBeNull();
  });
});

describe("wording", () => {
  it("says why an object was skipped", () => {
    expect(skipReason("no_interior")).toBe("too small to have an interior");
    expect(skipReason("absent")).toBe("absent");
  });

  it("parses number lists with commas, semicolons or spaces", () => {
    expect(parseNumberList(" 0.25,0.5 ; 0.75 ")).toEqual([0.25, 0.5, 0.75]);
    expect(parseNumberList("")).toEqual([]);
  });
});
