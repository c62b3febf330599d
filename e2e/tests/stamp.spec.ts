import { expect, test } from "@playwright/test";
import { decodeStamp, encodeStampForTest, stampBlockSize } from "../helpers/stamp";

// The decoder on its own (no browser): round trips and rejections.
test.describe("decodeStamp", () => {
  test("round-trips frame indices at several frame sizes", () => {
    for (const [w, h] of [
      [640, 360],
      [512, 384],
      [1920, 1080],
      [64, 48],
    ] as const) {
      for (const t of [0, 1, 2, 37, 95, 1000, 2047]) {
        expect(decodeStamp(encodeStampForTest(t, w, h), w, h), `${w}x${h} t=${t}`).toBe(t);
      }
    }
  });

  test("block size follows the generator", () => {
    expect(stampBlockSize(640, 360)).toBe(8);
    expect(stampBlockSize(1920, 1080)).toBe(16);
    expect(stampBlockSize(4096, 2160)).toBe(32);
  });

  test("returns null for frames without a stamp", () => {
    const black = new Uint8ClampedArray(640 * 360 * 4);
    const white = new Uint8ClampedArray(640 * 360 * 4).fill(255);
    expect(decodeStamp(black, 640, 360)).toBeNull();
    expect(decodeStamp(white, 640, 360)).toBeNull();
    expect(decodeStamp(encodeStampForTest(5, 40, 40), 40, 40)).toBeNull(); // too small for a stamp
  });

  test("a flipped bit fails the parity check", () => {
    const w = 640;
    const h = 360;
    const px = encodeStampForTest(6, w, h);
    // block 15 (parity) sits at x, y ∈ [4b, 5b) with b = 8: invert it
    for (let y = 32; y < 40; y++) {
      for (let x = 32; x < 40; x++) {
        const i = (y * w + x) * 4;
        px[i] = px[i + 1] = px[i + 2] = 255 - (px[i] ?? 0);
      }
    }
    expect(decodeStamp(px, w, h)).toBeNull();
  });
});
