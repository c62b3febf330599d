import { ApiError, NetworkError, apiErrorFrom } from "./errors";

/**
 * Streamed downloads through fetch(): the export endpoint writes the archive while it reads the
 * database, so there is no Content-Length and the only honest progress is "bytes so far".
 * The pure parts (header parsing, the counting reader, the throttle) are exported for tests.
 */

export interface DownloadProgress {
  received: number;
  /** From Content-Length when the server sends one (the export stream does not). */
  total: number | null;
}

export interface DownloadResult {
  blob: Blob;
  filename: string;
  bytes: number;
  headers: Headers;
}

/**
 * The file name of a `Content-Disposition` header. RFC 6266: `filename*` (RFC 5987,
 * `charset'lang'percent-encoded`) wins over the plain `filename`, which may be an ASCII
 * stand-in. Path parts are dropped; null when there is no usable name.
 */
export function filenameFromDisposition(header: string | null): string | null {
  if (!header) return null;
  let plain: string | null = null;
  let extended: string | null = null;
  for (const [key, value] of dispositionParams(header)) {
    if (key === "filename*") extended ??= decodeExtValue(value);
    else if (key === "filename") plain ??= value;
  }
  const name = extended ?? plain;
  if (name === null) return null;
  const base = name.split(/[/\\]/).pop()?.trim() ?? "";
  return base === "" || base === "." || base === ".." ? null : base;
}

/** `attachment; a=b; c="d; e"` → [["a","b"],["c","d; e"]] (quoted strings may hold `;`). */
function dispositionParams(header: string): [string, string][] {
  const out: [string, string][] = [];
  const re = /;\s*([^\s=;]+)\s*=\s*(?:"((?:[^"\\]|\\.)*)"|([^;]*))/g;
  for (const m of header.matchAll(re)) {
    const key = (m[1] ?? "").toLowerCase();
    const quoted = m[2];
    const value = quoted !== undefined ? quoted.replace(/\\(.)/g, "$1") : (m[3] ?? "").trim();
    out.push([key, value]);
  }
  return out;
}

function decodeExtValue(value: string): string | null {
  const m = /^([\w!#$%&+^`{}~-]*)'[^']*'(.*)$/.exec(value.trim());
  if (!m) return null;
  const charset = (m[1] ?? "").toLowerCase();
  const encoded = m[2] ?? "";
  try {
    if (charset === "utf-8") return decodeURIComponent(encoded);
    if (charset === "iso-8859-1") {
      return encoded.replace(/%([0-9a-f]{2})/gi, (_s, hex: string) => String.fromCharCode(parseInt(hex, 16)));
    }
  } catch {
    return null; // malformed percent-encoding: fall back to the plain name
  }
  return null;
}

/** A non-negative integer header ("X-Tracklabel-Tracks: 12"), else null. */
export function intHeader(headers: Headers, name: string): number | null {
  const raw = headers.get(name);
  if (raw === null || !/^\s*\d+\s*$/.test(raw)) return null;
  const n = Number(raw);
  return Number.isSafeInteger(n) ? n : null;
}

/**
 * Reads a body to the end, keeping the chunks and reporting the running byte count. A stream
 * that breaks off (server or network) rejects; an abort rejects with the AbortError.
 */
export async function readCounting(
  body: ReadableStream<Uint8Array>,
  onChunk: (received: number) => void,
): Promise<{ chunks: Uint8Array[]; received: number }> {
  const reader = body.getReader();
  const chunks: Uint8Array[] = [];
  let received = 0;
  try {
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      chunks.push(value);
      received += value.byteLength;
      onChunk(received);
    }
  } finally {
    reader.releaseLock();
  }
  return { chunks, received };
}

/**
 * Calls `fn` at most every `intervalMs`, so a fast stream of small chunks does not re-render the
 * page thousands of times a second. The latest value is never lost: it goes out when the
 * interval is over (a stream that stalls after a burst still shows the burst), or at `flush()`.
 */
export function throttle<T>(fn: (value: T) => void, intervalMs: number) {
  let last = -Infinity;
  let pending: { value: T } | null = null;
  let timer: ReturnType<typeof setTimeout> | null = null;
  const stopTimer = () => {
    if (timer !== null) clearTimeout(timer);
    timer = null;
  };
  const fire = () => {
    stopTimer();
    if (!pending) return;
    const { value } = pending;
    pending = null;
    last = Date.now();
    fn(value);
  };
  return {
    call(value: T) {
      pending = { value };
      const wait = last + intervalMs - Date.now();
      if (wait <= 0) fire();
      else timer ??= setTimeout(fire, wait);
    },
    flush: fire,
    cancel() {
      stopTimer();
      pending = null;
    },
  };
}

const isAbort = (err: unknown) => err instanceof DOMException && err.name === "AbortError";

/**
 * GET `url` as a file, with progress. Error answers (4xx/5xx with `{error, detail}`) become
 * ApiError exactly as in request(); a connection that fails or breaks off is a NetworkError.
 */
export async function downloadFile(
  url: string,
  options: {
    signal?: AbortSignal;
    /** The answer's headers, before the first byte of the body. */
    onStart?: (headers: Headers, filename: string) => void;
    onProgress?: (p: DownloadProgress) => void;
    fallbackName: string;
  },
): Promise<DownloadResult> {
  let response: Response;
  try {
    response = await fetch(url, {
      credentials: "same-origin",
      headers: { Accept: "application/zip, application/octet-stream, application/json" },
      signal: options.signal,
    });
  } catch (err) {
    if (isAbort(err)) throw err;
    throw new NetworkError();
  }
  if (!response.ok) throw apiErrorFrom(response.status, await response.text());
  if (!response.body) throw new ApiError(response.status, "bad_response", "The server sent an empty download.");
  const filename = filenameFromDisposition(response.headers.get("Content-Disposition")) ?? options.fallbackName;
  options.onStart?.(response.headers, filename);
  const total = intHeader(response.headers, "Content-Length");
  const progress = throttle<number>((received) => options.onProgress?.({ received, total }), 100);
  progress.call(0);
  let read: Awaited<ReturnType<typeof readCounting>>;
  try {
    read = await readCounting(response.body, (n) => progress.call(n));
  } catch (err) {
    progress.cancel();
    if (isAbort(err)) throw err;
    throw new NetworkError("The download broke off before the end; nothing was saved. Try again.");
  }
  progress.flush();
  const type = response.headers.get("Content-Type") ?? "application/octet-stream";
  return {
    blob: new Blob(read.chunks as BlobPart[], { type }),
    filename,
    bytes: read.received,
    headers: response.headers,
  };
}

/** Hand a blob to the browser's download manager under `filename`. */
export function saveBlob(blob: Blob, filename: string): void {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  a.rel = "noopener";
  a.style.display = "none";
  document.body.append(a);
  a.click();
  a.remove();
  // Revoking at once can cancel the save in some browsers; a minute is plenty to hand it over.
  window.setTimeout(() => URL.revokeObjectURL(url), 60_000);
}
