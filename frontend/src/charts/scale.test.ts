import { describe, expect, it } from "vitest";
import { bandScale, barGeometry, linearScale, niceStep, stackSegments, zeroBasedTicks } from "./scale";

describe("linearScale", () => {
  it("maps the domain onto the range, inverted y included", () => {
    const y = linearScale([0, 100], [200, 0]);
    expect(y(0)).toBe(200);
    expect(y(100)).toBe(0);
    expect(y(25)).toBe(150);
    expect(y.invert(150)).toBe(25);
  });

  it("maps a zero-width domain to the start of the range", () => {
    const s = linearScale([5, 5], [0, 10]);
    expect(s(5)).toBe(0);
    expect(s(99)).toBe(0);
  });
});

describe("niceStep / zeroBasedTicks", () => {
  it.each([
    [100, 4, 50], // 100/4 = 25 → 50
    [33.3, 4, 10], // 8.3 → 10
    [7, 4, 2], // 1.75 → 2
    [0.9, 4, 0.5], // 0.225 → 0.5
    [12, 4, 5], // 3 → 5
    [1000, 5, 200],
  ])("span %d in about %d steps → %d", (span, count, step) => {
    expect(niceStep(span, count)).toBeCloseTo(step, 12);
  });

  it("starts at zero and ends at a nice ceiling at or above the maximum", () => {
    expect(zeroBasedTicks(33.333)).toEqual([0, 10, 20, 30, 40]);
    expect(zeroBasedTicks(100)).toEqual([0, 50, 100]);
    expect(zeroBasedTicks(30)).toEqual([0, 10, 20, 30]);
    expect(zeroBasedTicks(3)).toEqual([0, 1, 2, 3]);
  });

  it("keeps count axes at whole numbers", () => {
    expect(zeroBasedTicks(1, 4)).toEqual([0, 0.5, 1]);
    expect(zeroBasedTicks(1, 4, 1)).toEqual([0, 1]);
    expect(zeroBasedTicks(3, 4, 1)).toEqual([0, 1, 2, 3]);
    expect(zeroBasedTicks(37, 4, 1)).toEqual([0, 10, 20, 30, 40]);
  });

  it("has no float drift with fractional steps", () => {
    expect(zeroBasedTicks(0.7, 7)).toEqual([0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
  });

  it("gives an axis for empty or all-zero data", () => {
    expect(zeroBasedTicks(0)).toEqual([0, 1]);
    expect(zeroBasedTicks(Number.NaN)).toEqual([0, 1]);
    expect(zeroBasedTicks(-3)).toEqual([0, 1]);
  });
});

describe("bandScale", () => {
  it("splits the range into equal bands with inner and outer padding", () => {
    // 4 bands, inner 0.2, outer 0.1: step = 400 / (4 − 0.2 + 0.2) = 100, band = 80, start = 10.
    const b = bandScale(4, [0, 400], 0.2, 0.1);
    expect(b.step).toBe(100);
    expect(b.bandwidth).toBe(80);
    expect(b.x(0)).toBe(10);
    expect(b.x(3)).toBe(310);
    expect(b.centre(1)).toBe(150);
    // The last band ends one outer padding before the end of the range.
    expect(b.x(3) + b.bandwidth).toBe(390);
  });

  it("respects a range that does not start at zero", () => {
    const b = bandScale(2, [50, 250], 0, 0);
    expect(b.x(0)).toBe(50);
    expect(b.x(1)).toBe(150);
    expect(b.bandwidth).toBe(100);
  });

  it("survives zero bands", () => {
    const b = bandScale(0, [0, 100]);
    expect(Number.isFinite(b.step)).toBe(true);
  });
});

describe("barGeometry", () => {
  const band = bandScale(4, [0, 400], 0.2, 0.1);
  const y = linearScale([0, 40], [200, 0]);

  it("draws from the baseline up to the value, proportional to it", () => {
    expect(barGeometry(20, 1, band, y)).toEqual({ x: 110, y: 100, width: 80, height: 100 });
    const a = barGeometry(10, 0, band, y);
    const b = barGeometry(30, 0, band, y);
    expect(a && b && b.height / a.height).toBeCloseTo(3, 12);
  });

  it("draws zero as a flat bar and null as nothing", () => {
    expect(barGeometry(0, 2, band, y)).toMatchObject({ height: 0, y: 200 });
    expect(barGeometry(null, 2, band, y)).toBeNull();
    expect(barGeometry(Number.NaN, 2, band, y)).toBeNull();
  });

  it("clips values above the axis and below zero", () => {
    expect(barGeometry(80, 0, band, y)).toMatchObject({ y: 0, height: 200 });
    expect(barGeometry(-5, 0, band, y)).toMatchObject({ height: 0 });
  });
});

describe("stackSegments", () => {
  it("places each share after the previous ones", () => {
    expect(stackSegments([33.3, 33.3, 33.4, 0])).toEqual([
      { start: 0, size: 33.3 },
      { start: 33.3, size: 33.3 },
      { start: 66.6, size: 33.4 },
      { start: 100, size: 0 },
    ]);
  });

  it("gives negative and non-finite values no room", () => {
    expect(stackSegments([-1, Number.NaN, 5])).toEqual([
      { start: 0, size: 0 },
      { start: 0, size: 0 },
      { start: 0, size: 5 },
    ]);
  });
});
