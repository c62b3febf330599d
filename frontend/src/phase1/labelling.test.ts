import { describe, expect, it } from "vitest";
import {
  taskScope,
  whichPoint,
  canGoNext,
  clampPosition,
  firstUnanswered,
  mergeAnswers,
  positionLabel,
  progressOf,
  resumePosition,
  submitBlocker,
  type LocalAnswer,
} from "./labelling";
import type { OutboxEntry } from "./outbox";

const frames = [5, 6, 7, 4, 3];
const vis = (x: number): LocalAnswer => ({ visible: true, x, y: 1.5 });
const entry = (frame: number, x: number | null, visible = x !== null): OutboxEntry => ({
  frame,
  visible,
  x,
  y: x === null ? null : 1.5,
  key: `k-${String(frame)}-${String(x)}`,
  at: 1,
});

describe("mergeAnswers", () => {
  it("takes the server's answers and lets the local outbox (newer) win", () => {
    const merged = mergeAnswers(
      frames,
      [
        { frame: 5, visible: true, x: 1.5, y: 1.5 },
        { frame: 6, visible: true, x: 2.5, y: 1.5 },
        { frame: 99, visible: true, x: 2.5, y: 1.5 }, // not in this segment
      ],
      [entry(6, null), entry(7, 9.5)],
    );
    expect([...merged.entries()].sort((a, b) => a[0] - b[0])).toEqual([
      [5, vis(1.5)],
      [6, { visible: false, x: null, y: null }],
      [7, vis(9.5)],
    ]);
  });
});

describe("resuming and moving", () => {
  it("resumes at the first unanswered frame in the segment's order", () => {
    const a = new Map([
      [5, vis(1)],
      [6, vis(1)],
      [4, vis(1)],
    ]);
    expect(firstUnanswered(frames, a)).toBe(2);
    expect(resumePosition(frames, a)).toBe(2);
    const all = new Map(frames.map((f) => [f, vis(1)]));
    expect(firstUnanswered(frames, all)).toBe(-1);
    expect(resumePosition(frames, all)).toBe(4);
    expect(resumePosition(frames, new Map())).toBe(0);
  });

  it("moves on only from an answered frame, and not past the last", () => {
    const a = new Map([[5, vis(1)]]);
    expect(canGoNext(0, frames, a)).toBe(true);
    expect(canGoNext(1, frames, a)).toBe(false);
    const all = new Map(frames.map((f) => [f, vis(1)]));
    expect(canGoNext(4, frames, all)).toBe(false);
    expect(clampPosition(-3, frames)).toBe(0);
    expect(clampPosition(12, frames)).toBe(4);
  });

  it("counts progress and says why submitting is not possible yet", () => {
    const a = new Map([
      [5, vis(1)],
      [6, vis(1)],
    ]);
    expect(progressOf(frames, a)).toEqual({ answered: 2, total: 5, complete: false });
    expect(submitBlocker(frames, a, 0)).toBe("3 frames still need an answer.");
    const all = new Map(frames.map((f) => [f, vis(1)]));
    expect(progressOf(frames, all).complete).toBe(true);
    expect(submitBlocker(frames, all, 2)).toBe("Waiting for your answers to be saved…");
    expect(submitBlocker(frames, all, 0)).toBeNull();
    expect(positionLabel(11, 180)).toBe("Frame 12 of 180");
  });
});

describe("what a task covers (issue 10 item 3)", () => {
  it("says how many frames, which ones, and that other sections are other tasks", () => {
    expect(taskScope({ frames: [1, 2, 3], segment_index: 0, segment_count: 1 })).toBe("3 frames of this point");
    const s = taskScope({ frames: [20, 21, 22, 23, 19], segment_index: 1, segment_count: 40 });
    expect(s).toBe("5 frames of this point (video frames 19–23, section 2 of 40; the other 39 sections are separate tasks — you do only this one)");
    expect(s).not.toMatch(/Part \d+ of \d+/);
    expect(taskScope({ frames: [5, 6], segment_index: 0, segment_count: 2 })).toContain("the other section is a separate task");
  });

  it("tells a new point from another section of the same one", () => {
    const seen = [
      { id: 10, point: "a" },
      { id: 11, point: "a" },
      { id: 12, point: "b" },
      { id: 13, point: "a" },
    ];
    expect(whichPoint(seen, 10)).toEqual({ task: 1, change: "first" });
    expect(whichPoint(seen, 11)).toEqual({ task: 2, change: "same" });
    expect(whichPoint(seen, 12)).toEqual({ task: 3, change: "new" });
    expect(whichPoint(seen, 13)).toEqual({ task: 4, change: "new" });
    expect(whichPoint(seen, 99)).toEqual({ task: 1, change: "first" });
  });
});
