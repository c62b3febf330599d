import type { Locator } from "@playwright/test";

/**
 * Reading the frame index back from the pixels on screen. The synthetic demo frames carry
 * their index as a pixel code in the top-left corner; decoding what the <canvas> shows proves
 * that the frame drawn is the frame requested (not just that the UI claims so).
 */

export interface FramePixels {
  /** RGBA, row-major, `width * height * 4` bytes, in the original frame's pixel grid. */
  pixels: Uint8ClampedArray;
  width: number;
  height: number;
  /** `data-frame` of the canvas at the moment the pixels were read. */
  dataFrame: number | null;
}

/**
 * The pixels of the frame currently drawn on the FrameView canvas, converted back from canvas
 * pixels to video pixels through the displayed viewport (the canvas exposes it as data-scale,
 * data-offset-x/y and data-video-width/height, all in backing-store pixels).
 */
export async function readCanvasFrame(canvas: Locator): Promise<FramePixels> {
  const result = await canvas.evaluate((el) => {
    const c = el as HTMLCanvasElement;
    const d = c.dataset;
    const width = Number(d.videoWidth);
    const height = Number(d.videoHeight);
    const scale = Number(d.scale);
    const ox = Number(d.offsetX);
    const oy = Number(d.offsetY);
    const out = document.createElement("canvas");
    out.width = width;
    out.height = height;
    const ctx = out.getContext("2d");
    if (!ctx) throw new Error("no 2d context");
    // Undo the viewport: the frame occupies [ox, ox + W·s) × [oy, oy + H·s) on the canvas.
    ctx.imageSmoothingEnabled = true;
    ctx.drawImage(c, ox, oy, width * scale, height * scale, 0, 0, width, height);
    const data = ctx.getImageData(0, 0, width, height).data;
    // Transfer as base64: far smaller than a JSON array of numbers.
    let bin = "";
    const chunk = 0x8000;
    for (let i = 0; i < data.length; i += chunk) {
      bin += String.fromCharCode(...data.subarray(i, i + chunk));
    }
    return { b64: btoa(bin), width, height, dataFrame: d.frame ?? null };
  });
  const buf = Buffer.from(result.b64, "base64");
  return {
    pixels: new Uint8ClampedArray(buf.buffer, buf.byteOffset, buf.byteLength),
    width: result.width,
    height: result.height,
    dataFrame: result.dataFrame === null ? null : Number(result.dataFrame),
  };
}

/** Decode the stamp of the frame on `canvas`; null when there is none. */
export async function decodeCanvasStamp(canvas: Locator): Promise<number | null> {
  const f = await readCanvasFrame(canvas);
  return decodeStamp(f.pixels, f.width, f.height);
}

// ============================================================================================
// STAMP LAYOUT — keep in step with the generator, backend/tracklabel/synth/stamp.py
// (`stamp_layout`, `read_frame_stamp`). Everything that knows the bit layout is below.
//
//  - block size b = 8 · max(1, floor(min(W, H) / 512)) original pixels;
//  - the stamp is the square [0, 6b)²: a white ring b wide around a 4 × 4 grid of b × b blocks;
//    block k = 4r + c covers x ∈ [(1+c)b, (2+c)b), y ∈ [(1+r)b, (2+r)b); black = 1, white = 0;
//  - bits 0..3 = sync pattern 1,0,1,0; bits 4..14 = frame index, MSB first; bit 15 = parity
//    (bits 4..15 have an even number of ones);
//  - a pixel is dark iff mean(R, G, B) < 128; one pixel is sampled per point.
// ============================================================================================

const GRID = 4;
const SYNC = [1, 0, 1, 0] as const;
const DATA_BITS = 11;

export function stampBlockSize(width: number, height: number): number {
  return 8 * Math.max(1, Math.floor(Math.min(width, height) / 512));
}

/**
 * Frame index stamped into an RGBA image of `width` × `height` pixels in the original frame's
 * pixel grid, or null if the image carries no valid stamp.
 */
export function decodeStamp(pixels: Uint8ClampedArray, width: number, height: number): number | null {
  if (pixels.length < width * height * 4) return null;
  return decodeStampWith(width, height, (x, y) => {
    const col = Math.min(Math.floor(x), width - 1);
    const row = Math.min(Math.floor(y), height - 1);
    const i = (row * width + col) * 4;
    return ((pixels[i] ?? 0) + (pixels[i + 1] ?? 0) + (pixels[i + 2] ?? 0)) / 3;
  });
}

/**
 * The decoder itself, over a function giving the mean of R, G, B at a point of the original
 * frame (in its pixels). Self-contained (no outer names), so benchmarks can inject its source
 * into a page and decode every frame the page paints, in the page.
 */
export function decodeStampWith(width: number, height: number, mean: (x: number, y: number) => number): number | null {
  const grid = 4;
  const sync = [1, 0, 1, 0];
  const dataBits = 11;
  const b = 8 * Math.max(1, Math.floor(Math.min(width, height) / 512));
  const side = (grid + 2) * b;
  if (side > width || side > height) return null;
  const dark = (x: number, y: number): boolean => mean(x, y) < 128;

  // The white ring around the grid: 8 points on its middle line.
  const ring = [0.5 * b, 3 * b, 5.5 * b];
  for (const y of ring) {
    for (const x of ring) {
      if (x === 3 * b && y === 3 * b) continue;
      if (dark(x, y)) return null;
    }
  }

  const bits: number[] = [];
  for (let k = 0; k < grid * grid; k++) {
    const r = Math.floor(k / grid);
    const c = k % grid;
    bits.push(dark((1.5 + c) * b, (1.5 + r) * b) ? 1 : 0);
  }
  if (sync.some((s, i) => bits[i] !== s)) return null;
  const payload = bits.slice(sync.length);
  if (payload.reduce((a, v) => a + v, 0) % 2 !== 0) return null;
  let t = 0;
  for (const bit of payload.slice(0, dataBits)) t = (t << 1) | bit;
  return t;
}

/** The inverse, for testing the decoder itself (mirrors `stamp_frame_index`). */
export function encodeStampForTest(t: number, width: number, height: number): Uint8ClampedArray {
  const px = new Uint8ClampedArray(width * height * 4).fill(0);
  for (let i = 3; i < px.length; i += 4) px[i] = 255;
  const b = stampBlockSize(width, height);
  const side = (GRID + 2) * b;
  const data = Array.from({ length: DATA_BITS }, (_, i) => (t >> (DATA_BITS - 1 - i)) & 1);
  const bits = [...SYNC, ...data, data.reduce((a, v) => a + v, 0) % 2];
  for (let y = 0; y < side; y++) {
    for (let x = 0; x < side; x++) {
      const inGrid = x >= b && x < 5 * b && y >= b && y < 5 * b;
      const k = inGrid ? Math.floor((y - b) / b) * GRID + Math.floor((x - b) / b) : -1;
      const v = k >= 0 && bits[k] === 1 ? 0 : 255;
      const i = (y * width + x) * 4;
      px[i] = px[i + 1] = px[i + 2] = v;
    }
  }
  return px;
}
