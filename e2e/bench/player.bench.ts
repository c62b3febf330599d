import { execFileSync } from "node:child_process";
import { writeFileSync } from "node:fs";
import { chromium as playwrightChromium, expect, test, type BrowserContext, type CDPSession, type Page } from "@playwright/test";
import { chromium } from "../chromium";
import { createBenchTrack, type BenchTrack } from "../helpers/benchVideo";
import { refinerContext } from "../helpers/refine";
import { decodeStampWith } from "../helpers/stamp";

/**
 * The refiner's player (issue 8, PRODUCT.md experience targets), in real Chromium against the
 * real server, on stamped synthetic videos (1280×720 and 1920×1080, 600 frames, JPEG): every
 * frame painted is checked by the index stamped in its pixels (decoded in the page right after
 * each draw). Beside it, in the same run, a bare page that only draws pre-decoded ImageBitmaps
 * on a canvas of the same size, with the same keys. Figures:
 *  - keypress → frame painted, p50 / p95 / p99, for ±1 and ±5 steps with a warm cache, player
 *    and bare page (target: player p95 ≤ 1.2 × bare p95);
 *  - holding D through the whole video and then A back: the longest time from a key repeat to
 *    its frame (or a later one) painted (target ≤ 50 ms);
 *  - a cold jump (timeline click to a frame never loaded): click → frame painted (p95 ≤ 150 ms);
 *  - playback at the video's fps: frames shown after their time (target < 1 %);
 *  - peak JS heap; frames held by the cache against its capacity.
 * And the memory test: a 1,000-frame 1080p video held through end to end, the renderer's
 * resident memory and the cache's frames measured against the stated bound.
 *
 * Time: "painted" is the first moment after the browser painted the drawn frame (a message
 * posted from the requestAnimationFrame after the draw: src/canvas/playerProbe.ts); the key's
 * time is its event timestamp (a capture listener installed before the app loads).
 */

const FRAMES = Number(process.env.BENCH_PLAYER_FRAMES ?? 600);
const MEMORY_FRAMES = Number(process.env.BENCH_PLAYER_MEMORY_FRAMES ?? 1000);
const FPS = 30;
const THINK_MS = 150;
/** Typical keyboard auto-repeat (X11 and macOS defaults are 25–33 per second). */
const REPEAT_MS = 33;
// A multiple of 5: the warm-up reaches it with Shift+D.
const START = Math.min(100, Math.floor(FRAMES / 20) * 5);
const PLAYER = "canvas.player-canvas";
const TARGETS = { stepRatio: 1.2, stallMs: 50, coldP95Ms: 150, latePct: 1 };

interface Draw {
  frame: number;
  drawnAt: number;
  paintedAt: number;
  seen?: number | null;
}
interface KeyEvent {
  key: string;
  /** The event's timestamp (when the browser made it). */
  t: number;
  /** performance.now() when the page's first listener got it. */
  at: number;
  repeat: boolean;
}

function percentile(values: number[], p: number): number {
  const sorted = [...values].sort((a, b) => a - b);
  if (sorted.length === 0) return NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1));
  return sorted[i] ?? NaN;
}

const f1 = (v: number) => (Number.isFinite(v) ? v.toFixed(1) : "n/a");
const pct = (values: number[]) => `p50 ${f1(percentile(values, 50))} / p95 ${f1(percentile(values, 95))} / p99 ${f1(percentile(values, 99))} ms (n ${String(values.length)})`;

/**
 * What runs in every benchmark page before its own scripts: the probe (draws recorded, each
 * drawn frame's stamp read from the canvas through its viewport attributes) and a key log.
 */
function instrumentation(): string {
  return `
const decodeStampWith = ${decodeStampWith.toString()};
window.__benchKeys = [];
for (const type of ["keydown", "pointerdown"]) {
  window.addEventListener(type, (e) => {
    if (type === "keydown" && ["Shift", "Control", "Alt", "Meta"].includes(e.key)) return;
    window.__benchKeys.push({ key: type === "keydown" ? e.key : "pointer", t: e.timeStamp, at: performance.now(), repeat: !!e.repeat });
  }, true);
}
window.__tracklabelPlayerPerf = {
  draws: [],
  read(canvas) {
    const d = canvas.dataset;
    const W = Number(d.videoWidth), H = Number(d.videoHeight), s = Number(d.scale), ox = Number(d.offsetX), oy = Number(d.offsetY);
    const b = 8 * Math.max(1, Math.floor(Math.min(W, H) / 512));
    const x0 = Math.max(0, Math.floor(ox)), y0 = Math.max(0, Math.floor(oy));
    const x1 = Math.min(canvas.width, Math.ceil(ox + 6 * b * s) + 1), y1 = Math.min(canvas.height, Math.ceil(oy + 6 * b * s) + 1);
    if (!(x1 > x0 && y1 > y0)) return null;
    const img = canvas.getContext("2d").getImageData(x0, y0, x1 - x0, y1 - y0);
    return decodeStampWith(W, H, (x, y) => {
      const cx = Math.floor(ox + x * s) - x0, cy = Math.floor(oy + y * s) - y0;
      if (cx < 0 || cy < 0 || cx >= img.width || cy >= img.height) return 255;
      const i = (cy * img.width + cx) * 4;
      return (img.data[i] + img.data[i + 1] + img.data[i + 2]) / 3;
    });
  },
};`;
}

/** The baseline: pre-decoded bitmaps of frames [from, to] drawn on a canvas, same keys. */
function barePage(): string {
  return `<!doctype html><html><head><meta charset="utf-8"><title>bare</title></head>
<body style="margin:0;background:#111418"><canvas id="c"></canvas><script>
(async () => {
  const p = new URLSearchParams(location.search);
  const [video, from, to, cw, ch, W, H] = ["video", "from", "to", "cw", "ch", "w", "h"].map((k) => Number(p.get(k)));
  const c = document.getElementById("c");
  const dpr = devicePixelRatio;
  c.style.width = cw + "px";
  c.style.height = ch + "px";
  c.width = Math.round(cw * dpr);
  c.height = Math.round(ch * dpr);
  const s = Math.min(c.width / W, c.height / H);
  const ox = (c.width - W * s) / 2, oy = (c.height - H * s) / 2;
  Object.assign(c.dataset, { videoWidth: W, videoHeight: H, scale: s, offsetX: ox, offsetY: oy });
  const ctx = c.getContext("2d");
  const bitmaps = new Map();
  for (let t = from; t <= to; t++) {
    const r = await fetch("/api/videos/" + video + "/frames/" + t);
    bitmaps.set(t, await createImageBitmap(await r.blob()));
  }
  const probe = window.__tracklabelPlayerPerf;
  let cur = from;
  const draw = (t) => {
    ctx.fillStyle = "#111418";
    ctx.fillRect(0, 0, c.width, c.height);
    ctx.imageSmoothingEnabled = true;
    ctx.imageSmoothingQuality = "high";
    ctx.drawImage(bitmaps.get(t), ox, oy, W * s, H * s);
    c.dataset.frame = String(t);
    const drawnAt = performance.now();
    const seen = probe.read(c);
    requestAnimationFrame(() => {
      const m = new MessageChannel();
      m.port1.onmessage = () => { probe.draws.push({ frame: t, drawnAt, paintedAt: performance.now(), seen }); m.port1.close(); };
      m.port2.postMessage(0);
    });
  };
  addEventListener("keydown", (e) => {
    const d = { d: 1, a: -1, D: 5, A: -5 }[e.key] || 0;
    const n = Math.min(to, Math.max(from, cur + d));
    if (!d || n === cur) return;
    cur = n;
    draw(cur);
  });
  draw(cur);
  document.body.dataset.ready = "true";
})();
</script></body></html>`;
}

async function draws(page: Page): Promise<Draw[]> {
  return page.evaluate(() => (window as unknown as { __tracklabelPlayerPerf: { draws: Draw[] } }).__tracklabelPlayerPerf.draws.slice());
}
async function keys(page: Page): Promise<KeyEvent[]> {
  return page.evaluate(() => (window as unknown as { __benchKeys: KeyEvent[] }).__benchKeys.slice());
}
async function waitFrame(page: Page, selector: string, t: number): Promise<void> {
  await page.waitForFunction(
    ([sel, want]) => (document.querySelector(sel) as HTMLCanvasElement | null)?.dataset.frame === want,
    [selector, String(t)] as const,
    { timeout: 30_000 },
  );
}

/** Frames painted whose stamp is not the frame the page says it drew. */
function wrongStamps(all: Draw[]): number {
  return all.filter((d) => d.seen !== d.frame).length;
}

/** Latency of each key: its event → the first paint of the frame it asked for. */
function latencies(keyLog: KeyEvent[], drawLog: Draw[], expected: number[]): number[] {
  const out: number[] = [];
  expect(keyLog.length, "one logged key event per key pressed").toBe(expected.length);
  keyLog.forEach((k, i) => {
    const d = drawLog.find((x) => x.frame === expected[i] && x.drawnAt >= k.t);
    if (d) out.push(d.paintedAt - k.t);
  });
  expect(out.length, "every key's frame painted").toBe(expected.length);
  return out;
}

/**
 * One round: 30 × D, 30 × A, 12 × Shift+D, 12 × Shift+A, from START and back to it. Three
 * rounds (180 single steps, 72 five-frame steps), so that a p95 is not one or two samples.
 */
const ROUND: [string, number][] = [
  ...Array.from({ length: 30 }, () => ["d", 1] as [string, number]),
  ...Array.from({ length: 30 }, () => ["a", -1] as [string, number]),
  ...Array.from({ length: 12 }, () => ["Shift+D", 5] as [string, number]),
  ...Array.from({ length: 12 }, () => ["Shift+A", -5] as [string, number]),
];
const ROUNDS = 3;
const STEPS: [string, number][] = Array.from({ length: ROUNDS }, () => ROUND).flat();

/** ±1 then ±5 steps from START, each after a think time (the cache is warm around the cursor). */
async function stepRun(page: Page, selector: string): Promise<{ one: number[]; five: number[]; wrong: number }> {
  const keysBefore = (await keys(page)).length;
  const drawsBefore = (await draws(page)).length;
  const expected: number[] = [];
  let t = START;
  for (const [key, delta] of STEPS) {
    t += delta;
    expected.push(t);
    await page.keyboard.press(key);
    await waitFrame(page, selector, t);
    await page.waitForTimeout(THINK_MS);
  }
  const log = (await keys(page)).slice(keysBefore);
  const drawn = (await draws(page)).slice(drawsBefore);
  const ms = latencies(log, drawn, expected);
  const one = ms.filter((_, i) => Math.abs(STEPS[i]?.[1] ?? 0) === 1);
  const five = ms.filter((_, i) => Math.abs(STEPS[i]?.[1] ?? 0) === 5);
  return { one, five, wrong: wrongStamps(drawn) };
}

/**
 * BENCH_PLAYER_PROFILE=<dir>: the page's JavaScript CPU profile (V8's sampler every 100 µs)
 * over a run, written as <dir>/<name>.cpuprofile (Chrome DevTools opens it). Returns the stop.
 */
async function startProfile(cdp: CDPSession): Promise<(name: string) => Promise<void>> {
  const dir = process.env.BENCH_PLAYER_PROFILE;
  if (!dir) return async () => undefined;
  await cdp.send("Profiler.enable");
  await cdp.send("Profiler.setSamplingInterval", { interval: 100 });
  await cdp.send("Profiler.start");
  return async (name) => {
    const { profile } = await cdp.send("Profiler.stop");
    writeFileSync(`${dir}/${name}.cpuprofile`, JSON.stringify(profile));
  };
}

class HeapSampler {
  peak = 0;
  /** Each sample's [start, end], wall clock ms (epochNow). */
  readonly samples: [number, number][] = [];
  private timer: ReturnType<typeof setInterval> | null = null;
  constructor(private readonly cdp: CDPSession) {}
  async start(): Promise<void> {
    await this.cdp.send("Performance.enable");
    this.timer = setInterval(() => {
      void this.sample();
    }, 1000);
  }
  async sample(): Promise<void> {
    const start = epochNow();
    try {
      const { metrics } = await this.cdp.send("Performance.getMetrics");
      this.samples.push([start, epochNow()]);
      const used = metrics.find((m) => m.name === "JSHeapUsedSize")?.value ?? 0;
      this.peak = Math.max(this.peak, used);
    } catch {
      // the page is closing
    }
  }
  async stop(): Promise<number> {
    if (this.timer) clearInterval(this.timer);
    await this.sample();
    return this.peak;
  }
}

async function openPlayer(context: BrowserContext, track: BenchTrack): Promise<Page> {
  await context.addInitScript({ content: instrumentation() });
  const page = await context.newPage();
  await page.goto("/");
  await page.getByRole("row").filter({ hasText: track.queueName }).getByRole("button").click();
  await waitFrame(page, PLAYER, 0);
  return page;
}

/**
 * Who answers frame requests: "nginx" behind the production proxy (deploy/nginx.conf serves the
 * files itself: playwright.bench.config.ts), else "the app".
 */
async function framesServedBy(page: Page, videoId: number): Promise<string> {
  const server = await page.evaluate(async (id) => (await fetch(`/api/videos/${String(id)}/frames/0`, { credentials: "same-origin" })).headers.get("server"), videoId);
  return server?.startsWith("nginx") ? "nginx (deploy/nginx.conf)" : "the app (no proxy)";
}

/** The wall clock in ms with sub-ms precision (Node's), comparable with a page's timeOrigin + now(). */
const epochNow = () => performance.timeOrigin + performance.now();

/** Where one held key's time went, all on the page's clock (ms). */
interface KeyTiming {
  total: number;
  /** the page's listener got it (page clock). */
  at: number;
  /** driver's send → the event's timestamp (the browser made the event). */
  toEvent: number;
  /** the event's timestamp → the page's first listener. */
  toPage: number;
  /** that listener → the frame drawn on the canvas. */
  toDraw: number;
  /** drawn → painted. */
  toPaint: number;
  /** a heap sample (a CDP call) was under way between the send and the paint. */
  heapSample: boolean;
  /** Which repeat of the hold it was (1 = the first). */
  key: number;
  /** When the page got it, wall clock (ms since the epoch): to match with the machine's logs. */
  wall: number;
}

const describeTiming = (k: KeyTiming) =>
  `${f1(k.total)} (key ${String(k.key)} at ${new Date(k.wall).toISOString().slice(11, 23)}, send→event ${f1(k.toEvent)}, →page ${f1(k.toPage)}, →drawn ${f1(k.toDraw)}, →painted ${f1(k.toPaint)}${k.heapSample ? ", heap sample" : ""})`;

/** Hold `key` (a keydown repeat every REPEAT_MS) until frame `to` is asked for. */
async function hold(
  page: Page,
  key: string,
  from: number,
  to: number,
  heap: HeapSampler,
): Promise<{ stall: number; p95: number; wrong: number; skipped: number; longest: KeyTiming[]; timings: KeyTiming[] }> {
  const keysBefore = (await keys(page)).length;
  const drawsBefore = (await draws(page)).length;
  const origin = await page.evaluate(() => performance.timeOrigin);
  const dir = to > from ? 1 : -1;
  const n = Math.abs(to - from);
  const sent: number[] = [];
  // BENCH_PLAYER_NET=1: each frame request's time (a diagnosis: it costs the driver some CPU).
  const net: { url: string; start: number; ms: number }[] = [];
  const onFinished = (r: import("@playwright/test").Request) => {
    if (!r.url().includes("/frames/")) return;
    const t = r.timing();
    net.push({ url: r.url().split("/frames/")[1] ?? "", start: t.startTime - origin, ms: t.responseEnd });
  };
  if (process.env.BENCH_PLAYER_NET) page.context().on("requestfinished", onFinished);
  const t0 = Date.now();
  for (let i = 0; i < n; i++) {
    const wait = t0 + i * REPEAT_MS - Date.now();
    if (wait > 0) await page.waitForTimeout(wait);
    sent.push(epochNow() - origin);
    await page.keyboard.down(key);
  }
  await page.keyboard.up(key);
  await waitFrame(page, PLAYER, to);
  await page.waitForTimeout(100);
  if (process.env.BENCH_PLAYER_NET) {
    page.context().off("requestfinished", onFinished);
    const slow = [...net].sort((a, b) => b.ms - a.ms).slice(0, 5);
    console.log(`    frame requests ${String(net.length)}: p50 ${f1(percentile(net.map((r) => r.ms), 50))} / p95 ${f1(percentile(net.map((r) => r.ms), 95))} ms; slowest ${slow.map((r) => `${r.url} at ${f1(r.start)}: ${f1(r.ms)}`).join(", ")}`);
  }
  const log = (await keys(page)).slice(keysBefore);
  const drawn = (await draws(page)).slice(drawsBefore);
  expect(log.length).toBe(n);
  const samples = heap.samples.map(([a, b]) => [a - origin, b - origin]);
  const ms: number[] = [];
  const timings: KeyTiming[] = [];
  log.forEach((k, i) => {
    const target = from + dir * (i + 1);
    const d = drawn.find((x) => (dir > 0 ? x.frame >= target : x.frame <= target) && x.drawnAt >= k.t);
    const total = d ? d.paintedAt - k.t : Infinity;
    ms.push(total);
    const s = sent[i] ?? NaN;
    const end = d?.paintedAt ?? Infinity;
    timings.push({
      total,
      at: k.at,
      toEvent: k.t - s,
      toPage: k.at - k.t,
      toDraw: d ? d.drawnAt - k.at : Infinity,
      toPaint: d ? d.paintedAt - d.drawnAt : Infinity,
      heapSample: samples.some(([a, b]) => (a ?? 0) < end && (b ?? 0) > s),
      key: i + 1,
      wall: origin + k.at,
    });
  });
  const painted = new Set(drawn.map((d) => d.frame));
  let skipped = 0;
  for (let i = 1; i <= n; i++) if (!painted.has(from + dir * i)) skipped++;
  const longest = [...timings].sort((a, b) => b.total - a.total).slice(0, 3);
  if (process.env.BENCH_PLAYER_NET) console.log(`    longest keys at ${longest.map((k) => f1(k.at)).join(", ")}`);
  return { stall: Math.max(...ms), p95: percentile(ms, 95), wrong: wrongStamps(drawn), skipped, longest, timings };
}

for (const size of [
  { width: 1280, height: 720 },
  { width: 1920, height: 1080 },
]) {
  const label = `${String(size.width)}×${String(size.height)}`;
  test(`player ${label}, ${String(FRAMES)} frames: steps vs a bare page, held keys, cold jumps, playback, heap`, async ({ browser, request, baseURL }) => {
    test.setTimeout(900_000);
    const track = await createBenchTrack(request, baseURL ?? "", `bench-player-${String(size.height)}`, { numFrames: FRAMES, ...size, fps: FPS });
    const context = await refinerContext(browser, baseURL ?? "", track.refiner, { width: 1280, height: 800 });
    const page = await openPlayer(context, track);
    const cdp = await context.newCDPSession(page);
    const heap = new HeapSampler(cdp);
    await heap.start();
    const canvasBox = await page.locator(PLAYER).boundingBox();
    if (!canvasBox) throw new Error("no player canvas");
    const capacity = Number(await page.locator(PLAYER).getAttribute("data-capacity"));
    const servedBy = await framesServedBy(page, track.videoId);

    // 1. Warm steps: go to START (held keys do it), settle, then step.
    await page.keyboard.press("Home");
    for (let t = 0; t < START; t += 5) await page.keyboard.press("Shift+D");
    await waitFrame(page, PLAYER, START);
    await page.waitForTimeout(1000);
    // BENCH_PLAYER_TRACE=<dir>: a Chromium performance trace of the player's warm steps.
    const traceDir = process.env.BENCH_PLAYER_TRACE;
    // BENCH_PLAYER_TRACE_CATEGORIES: a comma-separated list instead of Playwright's default set.
    const categories = process.env.BENCH_PLAYER_TRACE_CATEGORIES?.split(",");
    if (traceDir) await browser.startTracing(page, { path: `${traceDir}/player-${String(size.height)}.json`, screenshots: false, categories });
    const profiling = await startProfile(cdp);
    const player = await stepRun(page, PLAYER);
    await profiling(`player-${String(size.height)}`);
    if (traceDir) await browser.stopTracing();

    // 2. Cold jumps: timeline clicks to frames far from everything loaded so far.
    const timeline = page.locator("canvas.timeline-canvas");
    const tb = await timeline.boundingBox();
    if (!tb) throw new Error("no timeline");
    // The steps covered START .. START + 60; the cache holds a window around that.
    const visited = (f: number) => f >= START - capacity && f <= START + 60 + capacity;
    const free = Array.from({ length: FRAMES }, (_, f) => f).filter((f) => !visited(f)).length;
    // Random targets at least 20 frames apart fill about half of the free frames at most, so
    // ask for one per 40 free frames, from a fixed-seed generator (mulberry32), and give up on a
    // target after many draws rather than loop for ever.
    const jumps = Math.min(20, Math.floor(free / 40));
    expect(jumps, "the video is long enough for cold jumps").toBeGreaterThanOrEqual(3);
    const targets: number[] = [];
    let seed = 12345;
    const random = () => {
      seed = (seed + 0x6d2b79f5) | 0;
      let r = Math.imul(seed ^ (seed >>> 15), 1 | seed);
      r = (r + Math.imul(r ^ (r >>> 7), 61 | r)) ^ r;
      return ((r ^ (r >>> 14)) >>> 0) / 2 ** 32;
    };
    for (let draw = 0; targets.length < jumps && draw < 100_000; draw++) {
      const f = Math.floor(random() * FRAMES);
      if (visited(f) || targets.some((g) => Math.abs(g - f) < 20)) continue;
      targets.push(f);
    }
    expect(targets.length, "cold-jump targets found").toBe(jumps);
    const coldMs: number[] = [];
    // Each jump's parts: the frame's request sent and answered, the frame drawn (after the click).
    const coldParts = { sent: [] as number[], answered: [] as number[], drawn: [] as number[], painted: [] as number[] };
    let coldWrong = 0;
    const origin = await page.evaluate(() => performance.timeOrigin);
    const frameRequests: { url: string; start: number; end: number }[] = [];
    const onFrameRequest = (r: import("@playwright/test").Request) => {
      if (!r.url().includes("/frames/")) return;
      const t = r.timing();
      frameRequests.push({ url: r.url(), start: t.startTime - origin, end: t.startTime - origin + t.responseEnd });
    };
    page.context().on("requestfinished", onFrameRequest);
    if (traceDir) await browser.startTracing(page, { path: `${traceDir}/cold-${String(size.height)}.json`, screenshots: false, categories });
    for (const f of targets) {
      const k0 = (await keys(page)).length;
      const d0 = (await draws(page)).length;
      await page.mouse.click(tb.x + ((f + 0.5) / FRAMES) * tb.width, tb.y + tb.height / 2);
      await waitFrame(page, PLAYER, f);
      await page.waitForTimeout(400);
      const k = (await keys(page)).slice(k0).find((e) => e.key === "pointer");
      const drawn = (await draws(page)).slice(d0);
      const d = drawn.find((x) => x.frame === f);
      if (k && d) {
        coldMs.push(d.paintedAt - k.t);
        const r = frameRequests.find((x) => x.url.endsWith(`/frames/${String(f)}`) && x.start >= k.t - 1);
        if (r) {
          coldParts.sent.push(r.start - k.t);
          coldParts.answered.push(r.end - k.t);
        }
        coldParts.drawn.push(d.drawnAt - k.t);
        coldParts.painted.push(d.paintedAt - d.drawnAt);
      }
      coldWrong += wrongStamps(drawn);
    }
    page.context().off("requestfinished", onFrameRequest);
    if (traceDir) await browser.stopTracing();
    expect(coldMs.length).toBe(targets.length);

    // 3. Playback at the video's fps from frame 0, for 300 frames.
    await page.keyboard.press("Home");
    await waitFrame(page, PLAYER, 0);
    await page.waitForTimeout(1500);
    const p0 = (await draws(page)).length;
    await page.keyboard.press(" ");
    const playFrames = Math.min(300, FRAMES - 1);
    await page.waitForFunction(
      ([sel, n]) => Number((document.querySelector(sel) as HTMLCanvasElement | null)?.dataset.playShown ?? 0) >= n,
      [PLAYER, playFrames] as const,
      { timeout: 300_000 },
    );
    await page.keyboard.press(" ");
    const shown = Number(await page.locator(PLAYER).getAttribute("data-play-shown"));
    const late = Number(await page.locator(PLAYER).getAttribute("data-play-late"));
    const played = (await draws(page)).slice(p0).filter((d) => d.frame > 0);
    const playWrong = wrongStamps(played);
    // Each frame after the one before; the same frame again is its repaint at full quality
    // once playback stopped (PlayerView: settle), not a skip.
    const inOrder = played.every((d, i) => i === 0 || d.frame - (played[i - 1]?.frame ?? -1) <= 1);

    // 4. Hold D from frame 0 to the end, then A back to 0.
    await page.keyboard.press("Home");
    await waitFrame(page, PLAYER, 0);
    await page.waitForTimeout(1500);
    if (traceDir) await browser.startTracing(page, { path: `${traceDir}/hold-${String(size.height)}.json`, screenshots: false, categories });
    const holdProfiling = await startProfile(cdp);
    const forward = await hold(page, "d", 0, FRAMES - 1, heap);
    await page.waitForTimeout(1000);
    const backward = await hold(page, "a", FRAMES - 1, 0, heap);
    await holdProfiling(`hold-${String(size.height)}`);
    if (traceDir) await browser.stopTracing();
    const maxCached = Number(await page.locator(PLAYER).getAttribute("data-cached"));
    const heapPeak = await heap.stop();
    await page.close();

    // The bare page, same canvas size, same keys, frames START .. START + 60 pre-decoded.
    const bare = await context.newPage();
    await bare.route("**/__bench/bare*", (route) => route.fulfill({ contentType: "text/html", body: barePage() }));
    const q = new URLSearchParams({
      video: String(track.videoId),
      from: String(START),
      to: String(START + 60),
      cw: String(Math.round(canvasBox.width)),
      ch: String(Math.round(canvasBox.height)),
      w: String(size.width),
      h: String(size.height),
    });
    await bare.goto(`/__bench/bare?${q.toString()}`);
    await expect(bare.locator("body")).toHaveAttribute("data-ready", "true", { timeout: 120_000 });
    await bare.waitForTimeout(500);
    if (traceDir) await browser.startTracing(bare, { path: `${traceDir}/bare-${String(size.height)}.json`, screenshots: false, categories });
    const bareProfiling = await startProfile(await context.newCDPSession(bare));
    const base = await stepRun(bare, "#c");
    await bareProfiling(`bare-${String(size.height)}`);
    if (traceDir) await browser.stopTracing();
    await context.close();

    const ratio = percentile(player.one, 95) / percentile(base.one, 95);
    const ratio5 = percentile(player.five, 95) / percentile(base.five, 95);
    const stall = Math.max(forward.stall, backward.stall);
    const coldP95 = percentile(coldMs, 95);
    const latePct = (100 * late) / Math.max(1, shown);
    const wrong = player.wrong + base.wrong + coldWrong + playWrong + forward.wrong + backward.wrong;
    const pass = (ok: boolean) => (ok ? "PASS" : "FAIL");
    console.log(
      `BENCH player ${label} (${String(FRAMES)} frames, JPEG q90, Chromium ${browser.version()} headless, canvas ${String(Math.round(canvasBox.width))}×${String(Math.round(canvasBox.height))} CSS px, frames served by ${servedBy})`,
    );
    console.log(`  ±1 step  player ${pct(player.one)} | bare ${pct(base.one)} | p95 ratio ${ratio.toFixed(2)} (target ≤ ${String(TARGETS.stepRatio)}): ${pass(ratio <= TARGETS.stepRatio)}`);
    console.log(`  ±5 step  player ${pct(player.five)} | bare ${pct(base.five)} | p95 ratio ${ratio5.toFixed(2)} (target ≤ ${String(TARGETS.stepRatio)}): ${pass(ratio5 <= TARGETS.stepRatio)}`);
    console.log(
      `  hold D 0→${String(FRAMES - 1)} then A back (a repeat every ${String(REPEAT_MS)} ms): longest key→painted ${f1(stall)} ms (target ≤ ${String(TARGETS.stallMs)}): ${pass(stall <= TARGETS.stallMs)}; ` +
        `p95 ${f1(forward.p95)} / ${f1(backward.p95)} ms; frames skipped ${String(forward.skipped)} / ${String(backward.skipped)}`,
    );
    const both = [...forward.timings, ...backward.timings];
    console.log(`    held keys' parts: event→page ${pct(both.map((k) => k.toPage))}; →drawn ${pct(both.map((k) => k.toDraw))}; →painted ${pct(both.map((k) => k.toPaint))}`);
    console.log(`    the 3 longest, D: ${forward.longest.map(describeTiming).join("; ")}`);
    console.log(`    the 3 longest, A: ${backward.longest.map(describeTiming).join("; ")}`);
    console.log(`  cold jump (timeline click → painted) ${pct(coldMs)} (target p95 ≤ ${String(TARGETS.coldP95Ms)}): ${pass(coldP95 <= TARGETS.coldP95Ms)}`);
    console.log(
      `    cold jumps' parts after the click: request sent ${pct(coldParts.sent)}; answered ${pct(coldParts.answered)}; drawn ${pct(coldParts.drawn)}; then painted ${pct(coldParts.painted)}`,
    );
    console.log(`  playback at ${String(FPS)} fps: ${String(shown)} frames shown, ${String(late)} late = ${latePct.toFixed(2)} % (target < ${String(TARGETS.latePct)} %): ${pass(latePct < TARGETS.latePct)}; in order: ${String(inOrder)}`);
    console.log(`  peak JS heap ${(heapPeak / 2 ** 20).toFixed(1)} MiB; decoded frames held ${String(maxCached)} (capacity ${String(capacity)}); painted frames with a wrong stamp: ${String(wrong)}`);
    expect(wrong, "every painted frame shows its own stamp").toBe(0);
    expect(inOrder, "playback never skips a frame").toBe(true);
    expect(maxCached).toBeLessThanOrEqual(capacity);
    expect.soft(ratio, "±1 p95 ratio").toBeLessThanOrEqual(TARGETS.stepRatio);
    expect.soft(ratio5, "±5 p95 ratio").toBeLessThanOrEqual(TARGETS.stepRatio);
    expect.soft(stall, "longest stall").toBeLessThanOrEqual(TARGETS.stallMs);
    expect.soft(coldP95, "cold jump p95").toBeLessThanOrEqual(TARGETS.coldP95Ms);
    expect.soft(latePct, "late frames %").toBeLessThan(TARGETS.latePct);
  });
}

/** Resident memory of a browser's renderer processes (KiB), from ps: the processes under `pid`. */
function rendererRssKiB(pid: number): number {
  const rows = execFileSync("ps", ["-eo", "pid=,ppid=,rss=,args="], { encoding: "utf8" })
    .split("\n")
    .map((l) => l.trim().match(/^(\d+)\s+(\d+)\s+(\d+)\s+(.*)$/))
    .filter((m): m is RegExpMatchArray => m !== null)
    .map((m) => ({ pid: Number(m[1]), ppid: Number(m[2]), rss: Number(m[3]), args: m[4] ?? "" }));
  const family = new Set([pid]);
  for (let changed = true; changed; ) {
    changed = false;
    for (const r of rows) {
      if (!family.has(r.pid) && family.has(r.ppid)) {
        family.add(r.pid);
        changed = true;
      }
    }
  }
  return rows.filter((r) => family.has(r.pid) && r.args.includes("--type=renderer")).reduce((a, r) => a + r.rss, 0);
}

test(`memory: a ${String(MEMORY_FRAMES)}-frame 1080p video held end to end stays within the cache's bound`, async ({ request, baseURL }) => {
  test.setTimeout(900_000);
  const track = await createBenchTrack(request, baseURL ?? "", "bench-player-memory", { numFrames: MEMORY_FRAMES, width: 1920, height: 1080, fps: FPS });
  // A browser of its own, so its renderer processes can be measured.
  const server = await playwrightChromium.launchServer({ ...chromium.launchOptions, headless: true });
  const pid = server.process().pid ?? -1;
  const browser = await playwrightChromium.connect(server.wsEndpoint());
  try {
    const context = await refinerContext(browser, baseURL ?? "", track.refiner, { width: 1280, height: 800 });
    const page = await openPlayer(context, track);
    const cdp = await context.newCDPSession(page);
    const heap = new HeapSampler(cdp);
    await heap.start();
    const capacity = Number(await page.locator(PLAYER).getAttribute("data-capacity"));
    const servedBy = await framesServedBy(page, track.videoId);
    await page.waitForTimeout(1500);
    const rssStart = rendererRssKiB(pid);
    let rssPeak = rssStart;
    let cachedPeak = 0;
    const sampler = setInterval(() => {
      rssPeak = Math.max(rssPeak, rendererRssKiB(pid));
    }, 500);
    const cachedTimer = setInterval(() => {
      void page
        .locator(PLAYER)
        .getAttribute("data-cached")
        .then((v) => {
          cachedPeak = Math.max(cachedPeak, Number(v ?? 0));
        })
        .catch(() => undefined);
    }, 700);
    const forward = await hold(page, "d", 0, MEMORY_FRAMES - 1, heap);
    const backward = await hold(page, "a", MEMORY_FRAMES - 1, 0, heap);
    clearInterval(sampler);
    clearInterval(cachedTimer);
    const heapPeak = await heap.stop();
    const frameBytes = 1920 * 1080 * 4;
    const fullMiB = (capacity * frameBytes) / 2 ** 20;
    // Each frame may also hold its fit-size copy: at most 0.6² of its pixels (PlayerView.ts).
    const boundMiB = fullMiB * (1 + 0.6 ** 2);
    console.log(
      `BENCH player memory ${String(MEMORY_FRAMES)} frames 1920×1080: cache capacity ${String(capacity)} frames = ${fullMiB.toFixed(0)} MiB of decoded pixels (budget 256 MiB), ` +
        `with their fit-size copies at most ${boundMiB.toFixed(0)} MiB; ` +
        `frames held at most ${String(cachedPeak)}; renderer RSS ${(rssStart / 1024).toFixed(0)} MiB after the first frame, peak ${(rssPeak / 1024).toFixed(0)} MiB ` +
        `over ${String(2 * (MEMORY_FRAMES - 1))} steps; peak JS heap ${(heapPeak / 2 ** 20).toFixed(1)} MiB; longest key→painted ${f1(Math.max(forward.stall, backward.stall))} ms; ` +
        `wrong stamps ${String(forward.wrong + backward.wrong)}; frames served by ${servedBy}`,
    );
    expect(forward.wrong + backward.wrong).toBe(0);
    expect(cachedPeak).toBeLessThanOrEqual(capacity);
    // Bounded: all 1,000 decoded frames would be 7.9 GiB; the renderer stays within the bound
    // plus what a page costs anyway.
    expect(rssPeak / 1024).toBeLessThan(boundMiB + 700);
    await context.close();
  } finally {
    await browser.close();
    await server.close();
  }
});
