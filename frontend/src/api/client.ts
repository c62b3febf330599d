import { ApiError, NetworkError, apiErrorFrom } from "./errors";

/**
 * The one place that talks HTTP to the backend. Same origin, cookie session; unsafe methods
 * carry the CSRF token the server handed out with the session.
 */

export const CSRF_HEADER = "X-CSRF-Token";
const UNSAFE = new Set(["POST", "PUT", "PATCH", "DELETE"]);

let csrfToken: string | null = null;

export function setCsrfToken(token: string | null): void {
  csrfToken = token;
}

export function getCsrfToken(): string | null {
  return csrfToken;
}

export type Method = "GET" | "POST" | "PUT" | "PATCH" | "DELETE";

export interface RequestOptions {
  method?: Method;
  /** JSON-serialised unless it is FormData (then the browser sets the multipart boundary). */
  body?: unknown;
  signal?: AbortSignal;
  headers?: Record<string, string>;
}

export function isUnsafe(method: string): boolean {
  return UNSAFE.has(method.toUpperCase());
}

export function buildHeaders(method: string, body: unknown, extra?: Record<string, string>): Headers {
  const headers = new Headers(extra);
  headers.set("Accept", "application/json");
  if (body !== undefined && !(body instanceof FormData)) {
    headers.set("Content-Type", "application/json");
  }
  if (isUnsafe(method) && csrfToken) {
    headers.set(CSRF_HEADER, csrfToken);
  }
  return headers;
}

/** Fetch JSON from `path` (e.g. "/api/datasets"); throws ApiError / NetworkError. */
export async function request<T>(path: string, options: RequestOptions = {}): Promise<T> {
  const method = options.method ?? "GET";
  const { body } = options;
  let response: Response;
  try {
    response = await fetch(path, {
      method,
      credentials: "same-origin",
      headers: buildHeaders(method, body, options.headers),
      body: body === undefined ? undefined : body instanceof FormData ? body : JSON.stringify(body),
      signal: options.signal,
    });
  } catch (err) {
    if (err instanceof DOMException && err.name === "AbortError") throw err;
    throw new NetworkError();
  }
  const text = await response.text();
  if (!response.ok) {
    throw apiErrorFrom(response.status, text);
  }
  if (response.status === 204 || text === "") {
    return undefined as T;
  }
  try {
    return JSON.parse(text) as T;
  } catch {
    throw new ApiError(response.status, "bad_response", "The server sent an unreadable answer.");
  }
}

export interface UploadProgress {
  loaded: number;
  total: number;
  /** 0..1, or null when the browser cannot tell the total size. */
  fraction: number | null;
}

/**
 * Multipart POST through XMLHttpRequest, because fetch() still has no upload progress events.
 * Same error contract as request().
 */
export function upload<T>(
  path: string,
  form: FormData,
  onProgress?: (p: UploadProgress) => void,
  signal?: AbortSignal,
): Promise<T> {
  return new Promise<T>((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open("POST", path);
    xhr.withCredentials = true;
    xhr.setRequestHeader("Accept", "application/json");
    if (csrfToken) xhr.setRequestHeader(CSRF_HEADER, csrfToken);
    xhr.upload.onprogress = (e) => {
      onProgress?.({
        loaded: e.loaded,
        total: e.total,
        fraction: e.lengthComputable && e.total > 0 ? e.loaded / e.total : null,
      });
    };
    xhr.onload = () => {
      const text = xhr.responseText;
      if (xhr.status < 200 || xhr.status >= 300) {
        reject(apiErrorFrom(xhr.status, text));
        return;
      }
      try {
        resolve((text ? JSON.parse(text) : undefined) as T);
      } catch {
        reject(new ApiError(xhr.status, "bad_response", "The server sent an unreadable answer."));
      }
    };
    xhr.onerror = () => {
      reject(new NetworkError("The upload was interrupted: the server could not be reached."));
    };
    xhr.onabort = () => {
      reject(new DOMException("Upload aborted", "AbortError"));
    };
    if (signal) {
      if (signal.aborted) {
        xhr.abort();
        return;
      }
      signal.addEventListener("abort", () => xhr.abort(), { once: true });
    }
    xhr.send(form);
  });
}
