import { describe, expect, it } from "vitest";
import { TrackEditor, type Proposal, type WirePoint } from "./trackEditor";
import { assistSummary, nextToCheck, planAssist, spanProposals } from "./assist";
import { PROVENANCE, provenanceCodes, provenanceLists, spanAround } from "./provenance";
import { TIMELINE_COLOURS, playerRows } from "./timelineRows";
import { ViewedFrames } from "./viewedFrames";

const W = 200;
const H = 100;

/** 10 frames, the query at frame 0 (10, 10); every other frame at (50, 50), visible. */
function editor(provenance?: Parameters<typeof provenanceCodes>[1]) {
  const pts: WirePoint[] = Array.from({ length: 10 }, (_, t) => (t === 0 ? [10, 10, true] : [50, 50, true]));
  return new TrackEditor(pts, { width: W, height: H, queryFrame: 0, provenance });
}

function proposals(start: number, end: number, status: (t: number) => Proposal["status"]): Proposal[] {
  const out: Proposal[] = [];
  for (let t = start; t <= end; t++) {
    const s = t === start || t === end ? "keyframe" : status(t);
    out.push({ frame: t, x: s === "proposed" || s === "keyframe" ? 10 + t * 2.001 : null, y: s === "proposed" || s === "keyframe" ? 20 : null, status: s });
  }
  return out;
}

const codes = (e: TrackEditor) => Array.from(e.arrays.provenance);

describe("provenance lists", () => {
  it("round-trip through per-frame codes; out-of-range frames are ignored, unconfirmed wins a tie", () => {
    const c = provenanceCodes(6, { machine_frames: [1, 2, 9, -1], confirmed_frames: [3, 2], not_filled: [4] });
    expect(Array.from(c)).toEqual([0, 2, 2, 1, 3, 0]);
    expect(provenanceLists(c)).toEqual({ machine_frames: [1, 2], confirmed_frames: [3], not_filled: [4] });
  });

  it("the span around the cursor runs between the keyframes on either side", () => {
    const keys = [0, 4, 9];
    expect(spanAround(keys, 2)).toEqual({ start: 0, end: 4 });
    expect(spanAround(keys, 4)).toEqual({ start: 4, end: 9 }); // on a keyframe: the span after it
    expect(spanAround(keys, 9)).toEqual({ start: 4, end: 9 }); // on the last: the span before it
    expect(spanAround([0, 4], 6)).toBeNull();
    expect(spanAround([3, 8], 1)).toBeNull();
    expect(spanAround([5], 5)).toBeNull();
  });
});

describe("TrackEditor provenance", () => {
  it("starts from the given provenance, the query frame always human", () => {
    const e = editor({ machine_frames: [0, 2], confirmed_frames: [3] });
    expect(codes(e).slice(0, 4)).toEqual([PROVENANCE.human, PROVENANCE.human, PROVENANCE.unconfirmed, PROVENANCE.confirmed]);
    expect(e.provenanceWire()).toEqual({ machine_frames: [2], confirmed_frames: [3], not_filled: [] });
  });

  it("an assist is one undo step: proposals unconfirmed, uncertain frames marked not filled and left where they were", () => {
    const e = editor();
    e.place(5, 20, 20); // a hand keyframe
    const r = e.applyProposals("Assist", proposals(0, 5, (t) => (t === 3 ? "uncertain" : "proposed")));
    expect(r.edit?.changes.map((c) => c.t)).toEqual([1, 2, 3, 4]);
    expect(codes(e).slice(0, 6)).toEqual([0, 2, 2, 3, 2, 0]);
    expect(e.point(2)).toEqual({ x: Math.round((10 + 2 * 2.001) * 256) / 256, y: 20, visible: true });
    expect(e.point(3)).toEqual({ x: 50, y: 50, visible: true }); // not filled: untouched
    expect(e.point(5)).toEqual({ x: 20, y: 20, visible: true }); // the keyframe stays
    expect(e.provenanceWire()).toEqual({ machine_frames: [1, 2, 4], confirmed_frames: [], not_filled: [3] });
    expect(e.undo()?.label).toBe("Assist");
    expect(codes(e).slice(0, 6)).toEqual([0, 0, 0, 0, 0, 0]);
    expect(e.point(2)).toEqual({ x: 50, y: 50, visible: true });
    expect(e.undo()?.label).toBe("Place the point");
    e.redo();
    e.redo();
    expect(e.provenanceWire().machine_frames).toEqual([1, 2, 4]);
  });

  it("a proposal becomes confirmed on confirm, human on any hand edit, and undo restores each", () => {
    const e = editor();
    e.place(6, 30, 30);
    e.applyProposals("Assist", proposals(0, 6, () => "proposed"));
    const proposed = e.point(1);
    expect(e.confirm([1]).edit?.label).toBe("Confirm the proposal");
    expect(e.provenance(1)).toBe(PROVENANCE.confirmed);
    expect(e.point(1)).toEqual(proposed); // confirmed unchanged
    expect(e.confirm([1]).refused).toBe("not-proposed"); // nothing left to confirm there
    e.nudge(2, 1, 0);
    expect(e.provenance(2)).toBe(PROVENANCE.human);
    e.toggleVisible(3);
    expect(e.provenance(3)).toBe(PROVENANCE.human);
    const p4 = e.point(4);
    e.place(4, p4.x, p4.y); // a click on the proposal itself: the position is now a person's
    expect(e.provenance(4)).toBe(PROVENANCE.human);
    expect(e.provenanceWire()).toEqual({ machine_frames: [5], confirmed_frames: [1], not_filled: [] });
    e.undo();
    e.undo();
    e.undo();
    expect(e.provenanceWire()).toEqual({ machine_frames: [2, 3, 4, 5], confirmed_frames: [1], not_filled: [] });
    e.undo();
    expect(e.provenance(1)).toBe(PROVENANCE.unconfirmed);
  });

  it("confirming a span is one undo step over that span's proposals only", () => {
    const e = editor();
    e.place(4, 20, 20);
    e.place(8, 30, 30);
    e.applyProposals("A", proposals(0, 4, () => "proposed"));
    e.applyProposals("B", proposals(4, 8, () => "proposed"));
    const r = e.confirm(spanProposals(e, 2));
    expect(r.edit?.label).toBe("Confirm 3 proposals");
    expect(e.provenanceWire()).toEqual({ machine_frames: [5, 6, 7], confirmed_frames: [1, 2, 3], not_filled: [] });
    e.undo();
    expect(e.provenanceWire().machine_frames).toEqual([1, 2, 3, 5, 6, 7]);
  });

  it("keyframes: the query frame, hand edits of this pass and confirmed proposals; never unconfirmed or untouched frames", () => {
    const e = editor();
    expect(e.keyframes().map((k) => k.frame)).toEqual([0]);
    e.place(5, 20, 20);
    e.toggleVisible(8);
    expect(e.keyframes()).toEqual([
      { frame: 0, x: 10, y: 10, visible: true },
      { frame: 5, x: 20, y: 20, visible: true },
      { frame: 8, x: 50, y: 50, visible: false },
    ]);
    e.applyProposals("Assist", proposals(0, 5, () => "proposed"));
    expect(e.keyframes().map((k) => k.frame)).toEqual([0, 5, 8]);
    e.confirm([2]);
    expect(e.keyframes().map((k) => k.frame)).toEqual([0, 2, 5, 8]);
    e.toggleVisible(8);
    expect(e.keyframes().map((k) => k.frame)).toEqual([0, 2, 5]); // back where it started: not an edit
  });

  it("reset takes the server's head with its provenance and clears undo", () => {
    const e = editor();
    e.place(5, 20, 20);
    e.reset(e.toWire(), { machine_frames: [2], confirmed_frames: [0, 3] });
    expect(e.provenanceWire()).toEqual({ machine_frames: [2], confirmed_frames: [3], not_filled: [] });
    expect(e.history.canUndo).toBe(false);
  });
});

describe("assist planning", () => {
  it("asks for the span between the keyframes around the cursor, with only that span's keyframes", () => {
    const e = editor();
    e.place(4, 20, 20);
    e.place(9, 30, 30);
    const plan = planAssist(e, 6, "flow");
    expect(plan).toEqual({
      body: {
        start: 4,
        end: 9,
        mode: "flow",
        keyframes: [
          { frame: 4, x: 20, y: 20, visible: true },
          { frame: 9, x: 30, y: 30, visible: true },
        ],
      },
    });
  });

  it("refuses without a keyframe on both sides, or with no frame between them", () => {
    const e = editor();
    e.place(3, 20, 20);
    expect("refused" in planAssist(e, 5, "flow")).toBe(true);
    e.place(4, 21, 20);
    expect(planAssist(e, 3, "linear")).toEqual({ refused: "There is no frame between these two keyframes to fill." });
    expect(planAssist(e, 1, "linear")).toMatchObject({ body: { start: 0, end: 3, mode: "linear" } });
  });

  it("steps to the next frame that needs a person, either way", () => {
    const c = [0, 2, 1, 0, 3, 0, 2];
    expect(nextToCheck(c, 0, 1)).toBe(1);
    expect(nextToCheck(c, 1, 1)).toBe(4);
    expect(nextToCheck(c, 4, 1)).toBe(6);
    expect(nextToCheck(c, 6, 1)).toBeNull();
    expect(nextToCheck(c, 4, -1)).toBe(1);
    expect(nextToCheck(c, 1, -1)).toBeNull();
  });

  it("summarises an answer", () => {
    const frames = proposals(2, 8, (t) => (t === 4 ? "uncertain" : t === 5 ? "not_filled" : "proposed"));
    expect(assistSummary({ start: 2, end: 8, mode: "flow", frames, not_filled: [], seconds: 0.1 })).toBe(
      "Assist (flow), frames 3–9: 3 proposed, 1 uncertain, 1 not filled (a hidden keyframe). C confirms a proposal; place the unfilled frames by hand.",
    );
    expect(assistSummary({ start: 0, end: 3, mode: "linear", frames: proposals(0, 3, () => "proposed"), not_filled: [], seconds: 0 })).toBe(
      "Assist (linear), frames 1–4: 2 proposed. C confirms a proposal.",
    );
  });
});

describe("timeline rows", () => {
  it("an assist row colours proposals, confirmations and unfilled frames, and stripes what nobody checked", () => {
    const e = editor();
    const viewed = new ViewedFrames(10);
    const none = { spread: null, answers: null };
    expect(playerRows(e, viewed, none).map((r) => r.id)).not.toContain("assist"); // assist off, nothing proposed
    expect(playerRows(e, viewed, none, { assist: true }).map((r) => r.id)).toContain("assist");
    e.place(5, 20, 20);
    e.applyProposals("Assist", proposals(0, 5, (t) => (t === 3 ? "uncertain" : "proposed")));
    e.confirm([1]);
    const rows = playerRows(e, viewed, none);
    const assist = rows.find((r) => r.id === "assist");
    const visibility = rows.find((r) => r.id === "visibility");
    expect([0, 1, 2, 3, 4, 5].map((t) => assist?.colour?.(t) ?? null)).toEqual([
      null,
      TIMELINE_COLOURS.confirmed,
      TIMELINE_COLOURS.proposed,
      TIMELINE_COLOURS.notFilled,
      TIMELINE_COLOURS.proposed,
      null,
    ]);
    expect([0, 1, 2, 3, 4, 5].map((t) => visibility?.hatch?.(t))).toEqual([false, false, true, true, true, false]);
  });
});
