import type { ApiErrorBody } from "./types";

/** An HTTP error answer, carrying the server's `{error, detail}` when it sent one. */
export class ApiError extends Error {
  readonly status: number;
  readonly code: string;
  readonly detail: string;
  /** The whole JSON body, for errors that say more (a conflict's current head). */
  readonly body: Readonly<Record<string, unknown>>;

  constructor(status: number, code: string, detail: string, body: Record<string, unknown> = {}) {
    super(detail);
    this.name = "ApiError";
    this.status = status;
    this.code = code;
    this.detail = detail;
    this.body = body;
  }
}

/** Network failure (no HTTP answer at all), kept apart so the UI can say "offline". */
export class NetworkError extends Error {
  constructor(message = "The server could not be reached.") {
    super(message);
    this.name = "NetworkError";
  }
}

const FALLBACK_DETAIL: Record<number, string> = {
  400: "The request was not accepted.",
  401: "Please log in.",
  403: "You are not allowed to do this.",
  404: "Not found.",
  409: "This conflicts with existing data.",
  413: "The upload is larger than the server accepts.",
  415: "This file type is not supported.",
  422: "The request was not valid.",
};

function isErrorBody(value: unknown): value is ApiErrorBody {
  return (
    typeof value === "object" &&
    value !== null &&
    typeof (value as Record<string, unknown>).error === "string" &&
    typeof (value as Record<string, unknown>).detail === "string"
  );
}

/**
 * Build an ApiError from a status and a raw body text. Falls back to a generic message when
 * the body is not our JSON shape (a proxy's 413 page, FastAPI's own 422 list, an empty body).
 */
export function apiErrorFrom(status: number, bodyText: string): ApiError {
  let parsed: unknown;
  try {
    parsed = bodyText ? JSON.parse(bodyText) : undefined;
  } catch {
    parsed = undefined;
  }
  if (isErrorBody(parsed)) {
    return new ApiError(status, parsed.error, parsed.detail, parsed as unknown as Record<string, unknown>);
  }
  // FastAPI's default validation error: {"detail": [{"loc": [...], "msg": "..."}]}
  if (typeof parsed === "object" && parsed !== null) {
    const detail = (parsed as Record<string, unknown>).detail;
    if (typeof detail === "string") return new ApiError(status, "http_error", detail);
    if (Array.isArray(detail)) {
      const msgs = detail
        .map((d: unknown) =>
          typeof d === "object" && d !== null ? (d as Record<string, unknown>).msg : undefined,
        )
        .filter((m): m is string => typeof m === "string");
      if (msgs.length > 0) return new ApiError(status, "validation_error", msgs.join("; "));
    }
  }
  const detail = FALLBACK_DETAIL[status] ?? `The server answered with HTTP ${status}.`;
  return new ApiError(status, "http_error", detail);
}

/** One human-readable sentence for any error thrown by the client. */
export function errorMessage(err: unknown): string {
  if (err instanceof ApiError || err instanceof NetworkError) return err.message;
  if (err instanceof Error) return err.message;
  return "Something went wrong.";
}
