import { describe, expect, it } from "vitest";
import { binLabels, fmt } from "./qualityFormat";

describe("quality formatting", () => {
  it("formats figures with their unit and a dash for nothing", () => {
    expect(fmt(18.254, 1, " %")).toBe("18.3 %");
    expect(fmt(1.3, 2, " px")).toBe("1.30 px");
    expect(fmt(null, 2, " px")).toBe("—");
    expect(fmt(Number.NaN, 2)).toBe("—");
  });

  it("labels histogram bins from their edges, the last open", () => {
    expect(binLabels([0, 0.5, 1, 2, null])).toEqual(["0–0.5", "0.5–1", "1–2", "≥2"]);
    expect(binLabels([0])).toEqual([]);
  });
});
