import { describe, expect, it } from "vitest";
import { TrackEditor, quantize, type WirePoint } from "./trackEditor";

const W = 100;
const H = 50;

function editor(points?: WirePoint[]) {
  const pts: WirePoint[] = points ?? [
    [10, 10, true],
    [11, 10, true],
    [12.3, 10.7, false],
    [13, 11, true],
  ];
  return new TrackEditor(pts, { width: W, height: H, queryFrame: 0 });
}

describe("TrackEditor", () => {
  it("places a point on the 1/256 grid and marks it visible", () => {
    const e = editor();
    const r = e.place(2, 40.1234, 20.999);
    expect(r.edit?.changes).toHaveLength(1);
    expect(e.point(2)).toEqual({ x: quantize(40.1234), y: quantize(20.999), visible: true });
    expect(Math.fround(e.point(2).x)).toBe(e.point(2).x); // exact in float32
  });

  it("nudges in video pixels and keeps the point inside the frame", () => {
    const e = editor();
    e.nudge(1, 1, 0);
    e.nudge(1, 0, -5);
    expect(e.point(1)).toEqual({ x: 12, y: 5, visible: true });
    e.place(3, 99.5, 49.5);
    e.nudge(3, 5, 5);
    expect(e.point(3)).toEqual({ x: W - 1 / 256, y: H - 1 / 256, visible: true });
    e.place(3, 0.5, 0.5);
    e.nudge(3, -5, -5);
    expect(e.point(3)).toEqual({ x: 0, y: 0, visible: true });
  });

  it("does not move a hidden point, and refuses the query frame and points outside", () => {
    const e = editor();
    expect(e.nudge(2, 1, 1).refused).toBe("hidden");
    expect(e.place(0, 5, 5).refused).toBe("query-frame");
    expect(e.toggleVisible(0).refused).toBe("query-frame");
    expect(e.place(1, W, 3).refused).toBe("outside");
    expect(e.place(1, -0.1, 3).refused).toBe("outside");
    expect(e.history.canUndo).toBe(false);
  });

  it("toggles visibility and keeps the position", () => {
    const e = editor();
    e.toggleVisible(2);
    expect(e.point(2)).toEqual({ x: 12.3, y: 10.7, visible: true });
    e.toggleVisible(2);
    expect(e.point(2).visible).toBe(false);
  });

  it("undoes and redoes every kind of edit exactly", () => {
    const e = editor();
    const start = e.toWire();
    e.place(1, 30.5, 20.5);
    e.nudge(1, 1, 1);
    e.toggleVisible(3);
    const end = e.toWire();
    expect(e.undo()?.label).toBe("Mark hidden");
    expect(e.undo()?.label).toBe("Move the point");
    expect(e.undo()?.label).toBe("Place the point");
    expect(e.undo()).toBeNull();
    expect(e.toWire()).toEqual(start);
    e.redo();
    e.redo();
    e.redo();
    expect(e.toWire()).toEqual(end);
  });

  it("knows which frames differ from where the pass started", () => {
    const e = editor();
    e.place(1, 30, 20);
    e.toggleVisible(2);
    expect(e.editedFrames()).toEqual([1, 2]);
    e.undo();
    expect(e.editedFrames()).toEqual([1]);
    e.undo();
    expect(e.editedFrames()).toEqual([]);
    expect(e.isEdited(1)).toBe(false);
  });

  it("changes several frames as one undo step", () => {
    const e = editor();
    const r = e.setMany(
      "Fill",
      new Map([
        [0, { x: 1, y: 1, visible: true }], // the query frame: left alone
        [1, { x: 20, y: 20, visible: true }],
        [2, { x: 21, y: 21, visible: true }],
      ]),
    );
    expect(r.edit?.changes.map((c) => c.t)).toEqual([1, 2]);
    e.undo();
    expect(e.editedFrames()).toEqual([]);
  });

  it("counts changes and tells its listeners", () => {
    const e = editor();
    const seen: (string | null)[] = [];
    e.onChange((edit) => seen.push(edit?.label ?? null));
    const v0 = e.version;
    e.place(1, 5, 5);
    e.undo();
    e.reset(e.toWire());
    expect(seen).toEqual(["Place the point", "Place the point", null]);
    expect(e.version).toBe(v0 + 3);
    expect(e.history.canUndo).toBe(false);
  });

  it("restores a draft while remembering the start of the pass", () => {
    const base: WirePoint[] = [
      [1, 1, true],
      [2, 2, true],
    ];
    const draft: WirePoint[] = [
      [1, 1, true],
      [3, 3, false],
    ];
    const e = new TrackEditor(draft, { width: W, height: H, queryFrame: 0 }, base);
    expect(e.point(1)).toEqual({ x: 3, y: 3, visible: false });
    expect(e.editedFrames()).toEqual([1]);
    expect(e.baseWire()).toEqual(base);
  });
});
