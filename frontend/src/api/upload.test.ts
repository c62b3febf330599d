import { afterEach, describe, expect, it, vi } from "vitest";
import { CSRF_HEADER, setCsrfToken, upload, type UploadProgress } from "./client";
import { api } from "./endpoints";
import { ApiError, NetworkError } from "./errors";

/** Just enough of XMLHttpRequest to drive upload() from a test. */
class FakeXhr {
  static last: FakeXhr | null = null;
  method = "";
  url = "";
  headers: Record<string, string> = {};
  body: unknown = null;
  status = 0;
  responseText = "";
  withCredentials = false;
  upload: { onprogress: ((e: { loaded: number; total: number; lengthComputable: boolean }) => void) | null } = {
    onprogress: null,
  };
  onload: (() => void) | null = null;
  onerror: (() => void) | null = null;
  onabort: (() => void) | null = null;
  aborted = false;

  constructor() {
    FakeXhr.last = this;
  }
  open(method: string, url: string) {
    this.method = method;
    this.url = url;
  }
  setRequestHeader(name: string, value: string) {
    this.headers[name] = value;
  }
  send(body: unknown) {
    this.body = body;
  }
  abort() {
    this.aborted = true;
    this.onabort?.();
  }
  // test controls
  progress(loaded: number, total: number) {
    this.upload.onprogress?.({ loaded, total, lengthComputable: total > 0 });
  }
  respond(status: number, body: unknown) {
    this.status = status;
    this.responseText = typeof body === "string" ? body : JSON.stringify(body);
    this.onload?.();
  }
}

function installFakeXhr(): () => FakeXhr {
  vi.stubGlobal("XMLHttpRequest", FakeXhr);
  return () => {
    if (!FakeXhr.last) throw new Error("no XHR was made");
    return FakeXhr.last;
  };
}

afterEach(() => {
  vi.unstubAllGlobals();
  setCsrfToken(null);
  FakeXhr.last = null;
});

describe("upload()", () => {
  it("posts the form with the CSRF token and reports progress", async () => {
    const xhr = installFakeXhr();
    setCsrfToken("tok");
    const seen: UploadProgress[] = [];
    const form = new FormData();
    const p = upload<{ ok: boolean }>("/api/datasets/1/videos", form, (e) => seen.push(e));
    expect(xhr().method).toBe("POST");
    expect(xhr().headers[CSRF_HEADER]).toBe("tok");
    expect(xhr().body).toBe(form);
    xhr().progress(50, 200);
    xhr().progress(200, 200);
    xhr().respond(201, { ok: true });
    await expect(p).resolves.toEqual({ ok: true });
    expect(seen.map((s) => s.fraction)).toEqual([0.25, 1]);
  });

  it("reports an unknown total as fraction null", () => {
    const xhr = installFakeXhr();
    const seen: UploadProgress[] = [];
    void upload("/x", new FormData(), (e) => seen.push(e)).catch(() => undefined);
    xhr().progress(10, 0);
    expect(seen[0]?.fraction).toBeNull();
  });

  it("turns the server's {error, detail} into an ApiError", async () => {
    const xhr = installFakeXhr();
    const p = upload("/x", new FormData());
    xhr().respond(415, { error: "unsupported_media", detail: "notes.txt is not a video" });
    const err: unknown = await p.catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect(err).toMatchObject({ status: 415, detail: "notes.txt is not a video" });
  });

  it("explains a 413 without a JSON body", async () => {
    const xhr = installFakeXhr();
    const p = upload("/x", new FormData());
    xhr().respond(413, "<html>too big</html>");
    await expect(p).rejects.toMatchObject({ status: 413, detail: "The upload is larger than the server accepts." });
  });

  it("maps a dropped connection to NetworkError and abort to AbortError", async () => {
    const xhr = installFakeXhr();
    const p = upload("/x", new FormData());
    xhr().onerror?.();
    await expect(p).rejects.toBeInstanceOf(NetworkError);

    const controller = new AbortController();
    const q = upload("/x", new FormData(), undefined, controller.signal);
    controller.abort();
    await expect(q).rejects.toMatchObject({ name: "AbortError" });
    expect(xhr().aborted).toBe(true);
  });

  it("api.datasets.uploadVideo sends the file as field `file` and an optional name", async () => {
    const xhr = installFakeXhr();
    const file = new File(["abc"], "clip.mp4", { type: "video/mp4" });
    const p = api.datasets.uploadVideo(7, file, { name: "My clip" });
    expect(xhr().url).toBe("/api/datasets/7/videos");
    const form = xhr().body as FormData;
    expect((form.get("file") as File).name).toBe("clip.mp4");
    expect(form.get("name")).toBe("My clip");
    xhr().respond(201, { video: { id: 1 }, warnings: [] });
    await expect(p).resolves.toMatchObject({ warnings: [] });
  });
});
