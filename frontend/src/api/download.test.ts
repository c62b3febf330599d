import { afterEach, describe, expect, it, vi } from "vitest";
import { datasetsApi, exportUrl } from "./datasetsApi";
import { downloadFile, filenameFromDisposition, intHeader, readCounting, throttle } from "./download";
import { ApiError, NetworkError } from "./errors";

/** A body that arrives in the given chunks (and optionally breaks off after them). */
function chunkedBody(chunks: Uint8Array[], breakOff = false): ReadableStream<Uint8Array> {
  let i = 0;
  return new ReadableStream<Uint8Array>({
    pull(controller) {
      const next = chunks[i++];
      if (next) controller.enqueue(next);
      else if (breakOff) controller.error(new TypeError("network error"));
      else controller.close();
    },
  });
}

const bytes = (n: number, fill = 1) => new Uint8Array(n).fill(fill);

function stubFetch(response: () => Response) {
  const fn = vi.fn((_url: string, _init?: RequestInit) => Promise.resolve(response()));
  vi.stubGlobal("fetch", fn);
  return fn;
}

afterEach(() => {
  vi.unstubAllGlobals();
});

describe("filenameFromDisposition", () => {
  it.each<[string | null, string | null]>([
    ['attachment; filename="demo_itto.zip"', "demo_itto.zip"],
    ["attachment; filename=demo.csv", "demo.csv"],
    // What the backend sends: an ASCII stand-in plus the RFC 5987 name, which wins.
    [`attachment; filename="_t_d_ _itto.zip"; filename*=UTF-8''%C3%A9t%C3%A9%20%E2%9C%93_itto.zip`, "été ✓_itto.zip"],
    // filename* first, and the parameter name is case-insensitive.
    [`attachment; FILENAME*=utf-8''caf%C3%A9.pkl; filename="cafe.pkl"`, "café.pkl"],
    // A language tag is allowed between the quotes.
    ["attachment; filename*=UTF-8'en'report%20v2.zip", "report v2.zip"],
    ["attachment; filename*=iso-8859-1''caf%E9.zip", "café.zip"],
    // Quoted strings may hold ; and escaped quotes.
    ['attachment; filename="a;b \\"c\\".zip"', 'a;b "c".zip'],
    // Malformed percent-encoding or an unknown charset falls back to the plain name.
    [`attachment; filename="plain.zip"; filename*=UTF-8''bad%E0%A4%A.zip`, "plain.zip"],
    [`attachment; filename="plain.zip"; filename*=koi8-r''x.zip`, "plain.zip"],
    // Never a path.
    ['attachment; filename="../../etc/passwd"', "passwd"],
    ['attachment; filename="C:\\\\tmp\\\\x.zip"', "x.zip"],
    ['attachment; filename=".."', null],
    ["attachment", null],
    ["", null],
    [null, null],
  ])("%s → %s", (header, name) => {
    expect(filenameFromDisposition(header)).toBe(name);
  });
});

describe("intHeader", () => {
  it("reads non-negative integers only", () => {
    const h = new Headers({ "X-Tracklabel-Tracks": "12", "X-Bad": "1.5", "X-Neg": "-1", "X-Empty": "" });
    expect(intHeader(h, "X-Tracklabel-Tracks")).toBe(12);
    expect(intHeader(h, "x-tracklabel-tracks")).toBe(12);
    expect(intHeader(h, "X-Bad")).toBeNull();
    expect(intHeader(h, "X-Neg")).toBeNull();
    expect(intHeader(h, "X-Empty")).toBeNull();
    expect(intHeader(h, "X-Missing")).toBeNull();
  });
});

describe("readCounting", () => {
  it("counts the bytes of every chunk and keeps them in order", async () => {
    const seen: number[] = [];
    const { chunks, received } = await readCounting(chunkedBody([bytes(3, 1), bytes(5, 2), bytes(0), bytes(7, 3)]), (n) =>
      seen.push(n),
    );
    expect(received).toBe(15);
    expect(seen).toEqual([3, 8, 8, 15]);
    expect(chunks.map((c) => c.byteLength)).toEqual([3, 5, 0, 7]);
    const all = new Uint8Array(await new Blob(chunks as BlobPart[]).arrayBuffer());
    expect(Array.from(all.slice(2, 4))).toEqual([1, 2]);
  });

  it("rejects when the stream breaks off", async () => {
    await expect(readCounting(chunkedBody([bytes(4)], true), () => undefined)).rejects.toThrow("network error");
  });
});

describe("throttle", () => {
  afterEach(() => {
    vi.useRealTimers();
  });

  it("passes the first call, holds later ones to one per interval, and never loses the last", () => {
    vi.useFakeTimers();
    const got: number[] = [];
    const th = throttle<number>((v) => got.push(v), 100);
    th.call(1);
    vi.advanceTimersByTime(50);
    th.call(2);
    th.call(3);
    expect(got).toEqual([1]);
    // The stream stalls: the held value still goes out when the interval is over.
    vi.advanceTimersByTime(50);
    expect(got).toEqual([1, 3]);
    vi.advanceTimersByTime(500);
    th.call(4); // long after the last one: at once
    expect(got).toEqual([1, 3, 4]);
    th.call(5);
    th.flush();
    th.flush(); // nothing pending any more
    vi.advanceTimersByTime(500);
    expect(got).toEqual([1, 3, 4, 5]);
  });

  it("cancel drops what is pending", () => {
    vi.useFakeTimers();
    const got: number[] = [];
    const th = throttle<number>((v) => got.push(v), 100);
    th.call(1);
    th.call(2);
    th.cancel();
    vi.advanceTimersByTime(500);
    th.flush();
    expect(got).toEqual([1]);
  });
});

describe("downloadFile", () => {
  it("streams the body with progress, and names the file from Content-Disposition", async () => {
    const fetchFn = stubFetch(
      () =>
        new Response(chunkedBody([bytes(1000), bytes(2000), bytes(500)]), {
          status: 200,
          headers: {
            "Content-Type": "application/zip",
            "Content-Disposition": `attachment; filename="x.zip"; filename*=UTF-8''demo_itto.zip`,
          },
        }),
    );
    const progress: { received: number; total: number | null }[] = [];
    const onStart = vi.fn();
    const result = await downloadFile("/api/datasets/1/export?format=itto", {
      fallbackName: "fallback.zip",
      onStart,
      onProgress: (p) => progress.push(p),
    });
    expect(fetchFn).toHaveBeenCalledOnce();
    expect(fetchFn.mock.calls[0]?.[1]?.credentials).toBe("same-origin");
    expect(onStart).toHaveBeenCalledWith(expect.any(Headers), "demo_itto.zip");
    expect(result.filename).toBe("demo_itto.zip");
    expect(result.bytes).toBe(3500);
    expect(result.blob.size).toBe(3500);
    expect(result.blob.type).toBe("application/zip");
    // Throttled (the chunks come within 100 ms), but the first and the final count always arrive.
    expect(progress[0]).toEqual({ received: 0, total: null });
    expect(progress.at(-1)).toEqual({ received: 3500, total: null });
  });

  it("uses the fallback name without a Content-Disposition", async () => {
    stubFetch(() => new Response(chunkedBody([bytes(3)]), { status: 200 }));
    const result = await downloadFile("/x", { fallbackName: "dataset-1_csv.zip" });
    expect(result.filename).toBe("dataset-1_csv.zip");
  });

  it("turns the server's {error, detail} into an ApiError", async () => {
    stubFetch(
      () =>
        new Response(JSON.stringify({ error: "not_found", detail: "video 'a': 3 media file(s) missing" }), {
          status: 404,
          headers: { "Content-Type": "application/json" },
        }),
    );
    const err = await downloadFile("/x", { fallbackName: "f" }).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect(err).toMatchObject({ status: 404, code: "not_found", detail: "video 'a': 3 media file(s) missing" });
  });

  it("reports a stream that breaks off half-way as a NetworkError", async () => {
    stubFetch(() => new Response(chunkedBody([bytes(10)], true), { status: 200 }));
    const err = await downloadFile("/x", { fallbackName: "f" }).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(NetworkError);
    expect((err as Error).message).toMatch(/broke off/);
  });

  it("reports no connection as a NetworkError and passes an abort through", async () => {
    vi.stubGlobal("fetch", vi.fn(() => Promise.reject(new TypeError("Failed to fetch"))));
    await expect(downloadFile("/x", { fallbackName: "f" })).rejects.toBeInstanceOf(NetworkError);
    vi.stubGlobal("fetch", vi.fn(() => Promise.reject(new DOMException("aborted", "AbortError"))));
    await expect(downloadFile("/x", { fallbackName: "f" })).rejects.toMatchObject({ name: "AbortError" });
  });

  it("shows a determinate total when the server sends Content-Length", async () => {
    stubFetch(() => new Response(chunkedBody([bytes(4), bytes(6)]), { status: 200, headers: { "Content-Length": "10" } }));
    const progress: { received: number; total: number | null }[] = [];
    await downloadFile("/x", { fallbackName: "f", onProgress: (p) => progress.push(p) });
    expect(progress.at(-1)).toEqual({ received: 10, total: 10 });
  });
});

describe("datasetsApi.export", () => {
  it("asks for the format and revision, and reads the track counts from the headers", async () => {
    const fetchFn = stubFetch(
      () =>
        new Response(chunkedBody([bytes(100), bytes(50)]), {
          status: 200,
          headers: {
            "Content-Disposition": 'attachment; filename="demo.csv.zip"',
            "X-Tracklabel-Tracks": "3",
            "X-Tracklabel-Skipped-Tracks": "11",
          },
        }),
    );
    const progress: { received: number; tracks: number | null; filename: string }[] = [];
    const result = await datasetsApi.export(7, "csv", "phase1", { onProgress: (p) => progress.push(p) });
    expect(fetchFn.mock.calls[0]?.[0]).toBe("/api/datasets/7/export?format=csv&revision=phase1");
    expect(result).toMatchObject({ filename: "demo.csv.zip", bytes: 150, tracks: 3, skipped: 11 });
    // The counts are known from the headers, before the body has arrived.
    expect(progress[0]).toMatchObject({ received: 0, tracks: 3, filename: "demo.csv.zip" });
  });

  it("builds the export URL with encoded parameters", () => {
    expect(exportUrl("a b", "tapvid", "accepted")).toBe("/api/datasets/a%20b/export?format=tapvid&revision=accepted");
  });
});
