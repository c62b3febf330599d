import { describe, expect, it } from "vitest";
import { answerSpread, drawnTrack } from "./trackDraw";

describe("the phase-1 spread drawn with a track", () => {
  it("is kept only where two or more workers answered and their clicks differ", () => {
    const spread = answerSpread(5, [0, 3.5, 2, null, 4], [1, 2, 1, 2, 3]);
    expect(Array.from(spread ?? [])).toEqual([NaN, 3.5, NaN, NaN, 4]);
  });

  it("is absent without a consensus or without any disagreement", () => {
    expect(answerSpread(3, null, null)).toBeNull();
    expect(answerSpread(3, [0, 0, 0], [2, 2, 2])).toBeNull();
    expect(answerSpread(3, [1, 2, 3], [1, 1, 1])).toBeNull();
  });

  it("rides along with the track's arrays", () => {
    const t = drawnTrack(7, "#fff", [[1, 2, true], [3, 4, false]], { spread: [null, 6], answers: [1, 2] });
    expect(Array.from(t.xs)).toEqual([1, 3]);
    expect(Array.from(t.vis)).toEqual([1, 0]);
    expect(Array.from(t.spread ?? [])).toEqual([NaN, 6]);
    expect(drawnTrack(7, "#fff", [[1, 2, true]]).spread).toBeUndefined();
  });
});
