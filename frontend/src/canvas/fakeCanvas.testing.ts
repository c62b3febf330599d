import { vi } from "vitest";

/**
 * For unit tests: a canvas stand-in with the 2D calls ZoomView and PlayerView make, a CSS box
 * and a dataset. `draws` holds each drawImage call's numbers, `drawn` the images drawn.
 */
export function fakeCanvas(cssWidth: number, cssHeight: number) {
  const draws: number[][] = [];
  const drawn: unknown[] = [];
  const ctx = {
    setTransform: vi.fn(),
    fillRect: vi.fn(),
    clearRect: vi.fn(),
    fillStyle: "",
    imageSmoothingEnabled: true,
    imageSmoothingQuality: "low",
    drawImage: vi.fn((img: unknown, ...args: number[]) => {
      drawn.push(img);
      draws.push(args);
    }),
  };
  const canvas = {
    width: 300,
    height: 150,
    dataset: {} as Record<string, string>,
    getContext: () => ctx,
    getBoundingClientRect: () => ({ left: 0, top: 0, width: cssWidth, height: cssHeight }),
    addEventListener: vi.fn(),
    removeEventListener: vi.fn(),
  };
  return { canvas: canvas as unknown as HTMLCanvasElement, ctx, draws, drawn };
}
