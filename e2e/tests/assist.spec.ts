import { writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { expect, test, type Page } from "@playwright/test";
import { zipText } from "../helpers/labelled";
import { canvasTransform, clientToVideo, videoToClient } from "../helpers/phase1";
import {
  PLAYER,
  createRefineFixture,
  expectFrame,
  openFirstTrack,
  pointShown,
  q,
  refinerContext,
  revisionsOf,
  stepTo,
  waitSaved,
} from "../helpers/refine";
import { uxShot } from "../helpers/shots";

/**
 * Track assist in real Chromium (issue 12 item 2). The admin enables assist on the queue page; a
 * refiner places two keyframes, presses F, sees the proposed frames on the timeline (read back
 * from the canvas pixels), undoes and redoes the assist as one step, confirms two proposals and
 * edits a third. The stored revision must hold exactly that provenance, and the CSV export with
 * unconfirmed frames left out must omit exactly the frames still unconfirmed.
 */

interface AssistFrame {
  frame: number;
  x: number | null;
  y: number | null;
  status: "keyframe" | "proposed" | "uncertain" | "not_filled";
}

/** The timeline's colours (frontend/src/refine/timelineRows.ts TIMELINE_COLOURS). */
const COLOURS = { proposed: [0xa4, 0x5c, 0xff], confirmed: [0xd9, 0xc2, 0xff], notFilled: [0xff, 0x7a, 0x45] } as const;
type Colour = keyof typeof COLOURS;

/** Share of each colour's pixels in each frame's cell of the timeline row labelled `label`. */
async function rowShares(page: Page, label: string, frames: number[]): Promise<Record<number, Record<Colour, number>>> {
  return page.evaluate(
    ({ label, frames, colours }) => {
      const canvas = document.querySelector<HTMLCanvasElement>(".timeline-canvas");
      const span = [...document.querySelectorAll<HTMLElement>(".timeline-labels span")].find((s) => s.textContent === label);
      const ctx = canvas?.getContext("2d");
      if (!canvas || !span || !ctx) throw new Error(`no timeline row ${label}`);
      const box = canvas.getBoundingClientRect();
      const row = span.getBoundingClientRect();
      const ky = canvas.height / box.height;
      const n = Number(canvas.dataset.numFrames);
      const out: Record<number, Record<string, number>> = {};
      for (const t of frames) {
        // The cell without its edges (neighbours' antialiasing).
        const x0 = Math.ceil((t / n) * canvas.width) + 1;
        const x1 = Math.floor(((t + 1) / n) * canvas.width) - 1;
        const y0 = Math.ceil((row.top - box.top) * ky) + 1;
        const y1 = Math.floor((row.bottom - box.top) * ky) - 1;
        const data = ctx.getImageData(x0, y0, x1 - x0, y1 - y0).data;
        const shares: Record<string, number> = {};
        for (const [name, [r, g, b]] of Object.entries(colours)) {
          let hit = 0;
          for (let i = 0; i < data.length; i += 4) {
            if (Math.abs((data[i] ?? 0) - r) + Math.abs((data[i + 1] ?? 0) - g) + Math.abs((data[i + 2] ?? 0) - b) < 24) hit++;
          }
          shares[name] = hit / (data.length / 4);
        }
        out[t] = shares;
      }
      return out;
    },
    { label, frames, colours: COLOURS },
  ) as Promise<Record<number, Record<Colour, number>>>;
}

/** The colour a cell shows (share ≥ 20 %: a hatched cell is striped), or null. */
function cellColour(shares: Record<Colour, number> | undefined): Colour | null {
  if (!shares) return null;
  const [best, share] = (Object.entries(shares) as [Colour, number][]).sort((a, b) => b[1] - a[1])[0] ?? ["proposed", 0];
  return share >= 0.2 ? best : null;
}

async function provenanceShown(page: Page): Promise<string | undefined> {
  return page.locator(PLAYER).evaluate((el) => (el as HTMLCanvasElement).dataset.pointProvenance);
}

const range = (a: number, b: number) => Array.from({ length: b - a + 1 }, (_, i) => a + i);
const f32 = Math.fround;

test("assist: two keyframes, F, proposals on the timeline, one undo step, confirm two and edit one; stored and exported exactly", async ({
  browser,
  page: admin,
  request,
  baseURL,
}) => {
  test.setTimeout(150_000);
  const T = 30;
  const fx = await createRefineFixture(request, baseURL ?? "", "assist", { numFrames: T, width: 320, height: 240 });

  // The admin enables assist on the queue's page (it is off by default).
  await admin.goto(`/refine/queues/${String(fx.queueId)}`);
  const box = admin.getByRole("checkbox", { name: /Track assist/ });
  // A loaded machine may take a while to serve the page and to answer the PATCH and refetch.
  await expect(box).toBeVisible({ timeout: 20_000 });
  await expect(box).not.toBeChecked();
  await box.click();
  await expect(box).toBeChecked({ timeout: 15_000 });
  const queue = (await (await request.get(`/api/refine/queues/${String(fx.queueId)}`)).json()) as { assist_enabled: boolean };
  expect(queue.assist_enabled).toBe(true);

  const ctx = await refinerContext(browser, baseURL ?? "", fx.refiners[0] ?? "");
  const page = await ctx.newPage();
  await openFirstTrack(page, fx);

  // Two keyframes A < B, clicked on the truth, around the longest run of visible frames.
  const occ = fx.clip.track.occluded;
  let best = { a: 1, len: 0 };
  for (let a = 1; a < T; a++) {
    let len = 0;
    while (a + len < T && !occ[a + len]) len++;
    if (len > best.len) best = { a, len };
  }
  expect(best.len, "a run of visible frames to assist over").toBeGreaterThanOrEqual(8);
  const A = best.a;
  const B = Math.min(best.a + best.len - 1, A + 12);
  const keyAt: Record<number, [number, number]> = {};
  for (const t of [A, B]) {
    await stepTo(page, t);
    const tr = await canvasTransform(page, PLAYER);
    const truth = fx.clip.track.points[t] ?? [0, 0];
    const client = videoToClient(tr, { x: truth[0], y: truth[1] });
    await page.mouse.click(client.x, client.y);
    const clicked = clientToVideo(tr, client);
    keyAt[t] = [q(clicked.x), q(clicked.y)];
    expect(await pointShown(page)).toEqual([keyAt[t][0], keyAt[t][1], true]);
  }

  // F in the middle of the span asks for A..B with exactly those two keyframes.
  const mid = Math.floor((A + B) / 2);
  await stepTo(page, mid);
  const answered = page.waitForResponse((r) => r.url().endsWith("/assist") && r.request().method() === "POST");
  await page.keyboard.press("f");
  const response = await answered;
  expect(response.status(), await response.text()).toBe(200);
  const sent = response.request().postDataJSON() as { start: number; end: number; mode: string; keyframes: { frame: number }[] };
  expect(sent).toMatchObject({ start: A, end: B, mode: "flow" });
  expect(sent.keyframes.map((k) => k.frame)).toEqual([A, B]);
  const answer = (await response.json()) as { frames: AssistFrame[]; seconds: number };
  const proposed = answer.frames.filter((f) => f.status === "proposed");
  const unfilled = answer.frames.filter((f) => f.status === "uncertain" || f.status === "not_filled").map((f) => f.frame);
  expect(proposed.length, "flow proposes most frames of a visible run").toBeGreaterThanOrEqual(4);
  const P = proposed.map((f) => f.frame);
  await expect(page.getByTestId("assist-counts")).toHaveText(`${String(P.length)} unconfirmed · ${String(unfilled.length)} not filled · 0 confirmed`);

  // The timeline's assist row: proposed frames violet (hatched), unfilled ones orange, the rest nothing.
  const check = async (expected: (t: number) => Colour | null) => {
    const frames = range(0, T - 1);
    await expect
      .poll(async () => {
        const shares = await rowShares(page, "Assist", frames);
        return frames.filter((t) => cellColour(shares[t]) !== expected(t));
      })
      .toEqual([]);
  };
  const proposedOrNot = (t: number): Colour | null => (P.includes(t) ? "proposed" : unfilled.includes(t) ? "notFilled" : null);
  await check(proposedOrNot);
  // The canvas marks the point at the cursor as a proposal (and the badge says so).
  if (P.includes(mid)) {
    expect(await provenanceShown(page)).toBe("unconfirmed");
    await expect(page.getByTestId("provenance-badge")).toContainText("Proposed by assist");
  }
  await page.setViewportSize({ width: 1024, height: 640 });
  await uxShot(page, "assist-player-1024x640.png");
  await page.setViewportSize({ width: 1920, height: 1080 });
  await uxShot(page, "assist-player-1920x1080.png");
  await page.setViewportSize({ width: 1280, height: 800 });
  await uxShot(page, "assist-player-1280x800.png");

  // Undo takes the whole assist back in one step; redo brings it back.
  await page.keyboard.press("Control+z");
  await expect(page.getByTestId("assist-counts")).toHaveText("0 unconfirmed · 0 not filled · 0 confirmed");
  await check(() => null);
  await page.keyboard.press("Control+Shift+Z");
  await expect(page.getByTestId("assist-counts")).toHaveText(`${String(P.length)} unconfirmed · ${String(unfilled.length)} not filled · 0 confirmed`);
  await check(proposedOrNot);

  // N steps to the first frame to check; C confirms two proposals, → moves a third (now human).
  await stepTo(page, A);
  await page.keyboard.press("n");
  const firstToCheck = Math.min(...P, ...unfilled);
  await expectFrame(page, firstToCheck);
  const [c1, c2, e1] = P;
  if (c1 === undefined || c2 === undefined || e1 === undefined) throw new Error("three proposals needed");
  for (const t of [c1, c2]) {
    await stepTo(page, t);
    await page.keyboard.press("c");
    await expect.poll(() => provenanceShown(page)).toBe("confirmed");
  }
  await stepTo(page, e1);
  await page.keyboard.press("ArrowRight");
  await expect.poll(() => provenanceShown(page)).toBe("human");
  const rest = P.filter((t) => t !== c1 && t !== c2 && t !== e1);
  await expect(page.getByTestId("assist-counts")).toHaveText(`${String(rest.length)} unconfirmed · ${String(unfilled.length)} not filled · 2 confirmed`);
  await check((t) => (t === c1 || t === c2 ? "confirmed" : t === e1 ? null : proposedOrNot(t)));
  await waitSaved(page);

  // The stored revision: positions and provenance per frame exactly.
  const revisions = (await revisionsOf(request, fx.trackId)).filter((r) => r.phase === 2);
  const newest = revisions[revisions.length - 1];
  expect(newest?.meta.machine_frames).toEqual(rest);
  expect(newest?.meta.confirmed_frames).toEqual([c1, c2]);
  const byFrame = new Map(proposed.map((f) => [f.frame, f]));
  newest?.points.forEach(([x, y, v], t) => {
    const p = byFrame.get(t);
    const phase1 = fx.phase1[t] ?? [0, 0, false];
    const want: [number, number, boolean] =
      t === A || t === B
        ? [keyAt[t]?.[0] ?? 0, keyAt[t]?.[1] ?? 0, true]
        : t === e1 && p
          ? [q(q(p.x ?? 0) + 1), q(p.y ?? 0), true]
          : p
            ? [q(p.x ?? 0), q(p.y ?? 0), true]
            : [f32(phase1[0]), f32(phase1[1]), phase1[2]];
    expect([x, y, v], `frame ${String(t)}`).toEqual(want);
  });

  // CSV with unconfirmed frames left out: exactly the frames still unconfirmed are missing.
  const datasets = (await (await request.get("/api/datasets")).json()) as { id: number; name: string }[];
  const dataset = datasets.find((d) => d.name === fx.datasetName);
  expect(dataset).toBeDefined();
  const csvRows = async (unconfirmed: "keep" | "omit") => {
    const r = await request.get(`/api/datasets/${String(dataset?.id)}/export?format=csv&revision=newest&unconfirmed=${unconfirmed}`);
    expect(r.status()).toBe(200);
    const file = path.join(tmpdir(), `assist-${String(fx.trackId)}-${unconfirmed}.zip`);
    writeFileSync(file, await r.body());
    const lines = zipText(file, `${fx.datasetName}.csv`).trimEnd().split(/\r?\n/);
    return lines.slice(1).map((l) => l.split(",")).filter((c) => Number(c[1]) === fx.trackId);
  };
  const kept = await csvRows("keep");
  expect(kept.map((c) => Number(c[4]))).toEqual(range(0, T - 1));
  expect(kept.filter((c) => c[10] === "unconfirmed").map((c) => Number(c[4]))).toEqual(rest);
  expect(kept.filter((c) => c[10] === "confirmed").map((c) => Number(c[4]))).toEqual([c1, c2]);
  const omitted = await csvRows("omit");
  expect(omitted.map((c) => Number(c[4]))).toEqual(range(0, T - 1).filter((t) => !rest.includes(t)));
  expect(new Set(omitted.map((c) => c[10]))).toEqual(new Set(["human", "confirmed"]));
  console.log(
    `assist e2e: span ${String(A)}..${String(B)}, ${String(P.length)} proposed, ${String(unfilled.length)} not filled, server ${answer.seconds.toFixed(3)} s; ` +
      `stored machine_frames ${JSON.stringify(rest)}, confirmed ${JSON.stringify([c1, c2])}; CSV omit: ${String(omitted.length)} of ${String(kept.length)} rows`,
  );
  await ctx.close();
});
