import { afterEach, describe, expect, it, vi } from "vitest";
import { CSRF_HEADER, request, setCsrfToken } from "./client";
import { api } from "./endpoints";
import { ApiError, NetworkError, apiErrorFrom, errorMessage } from "./errors";
import { createQueryClient, shouldRetry } from "./queryClient";

function mockFetch(status: number, body: unknown, contentType = "application/json") {
  const fn = vi.fn((_url: string, _init?: RequestInit) =>
    Promise.resolve(
      new Response(status === 204 ? null : typeof body === "string" ? body : JSON.stringify(body), {
        status,
        headers: { "Content-Type": contentType },
      }),
    ),
  );
  vi.stubGlobal("fetch", fn);
  return fn;
}

const headersOf = (fn: ReturnType<typeof mockFetch>, call = 0) => new Headers(fn.mock.calls[call]?.[1]?.headers);

afterEach(() => {
  vi.unstubAllGlobals();
  setCsrfToken(null);
});

describe("request()", () => {
  it("returns parsed JSON", async () => {
    mockFetch(200, [{ id: 1, name: "demo" }]);
    await expect(request("/api/datasets")).resolves.toEqual([{ id: 1, name: "demo" }]);
  });

  it("turns {error, detail} into an ApiError with status and detail", async () => {
    mockFetch(409, { error: "conflict", detail: "A dataset named demo already exists." });
    const err = await request("/api/datasets", { method: "POST", body: { name: "demo" } }).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect(err).toMatchObject({
      status: 409,
      code: "conflict",
      detail: "A dataset named demo already exists.",
      message: "A dataset named demo already exists.",
    });
  });

  it("sends the CSRF token on unsafe methods only", async () => {
    const fn = mockFetch(200, {});
    setCsrfToken("tok-123");
    await request("/api/x");
    await request("/api/x", { method: "POST", body: {} });
    await request("/api/x", { method: "DELETE" });
    expect(headersOf(fn, 0).get(CSRF_HEADER)).toBeNull();
    expect(headersOf(fn, 1).get(CSRF_HEADER)).toBe("tok-123");
    expect(headersOf(fn, 1).get("Content-Type")).toBe("application/json");
    expect(headersOf(fn, 2).get(CSRF_HEADER)).toBe("tok-123");
  });

  it("handles 204 No Content", async () => {
    mockFetch(204, null);
    await expect(request("/api/auth/logout", { method: "POST" })).resolves.toBeUndefined();
  });

  it("reports an unreachable server as NetworkError", async () => {
    vi.stubGlobal("fetch", vi.fn(() => Promise.reject(new TypeError("fetch failed"))));
    await expect(request("/api/datasets")).rejects.toBeInstanceOf(NetworkError);
  });

  it("login remembers the CSRF token, logout forgets it", async () => {
    const fn = mockFetch(200, {
      user: { id: 1, username: "admin", role: "admin", display_name: "Admin" },
      csrf_token: "from-login",
    });
    await api.auth.login({ username: "admin", password: "pw" });
    expect(headersOf(fn, 0).get(CSRF_HEADER)).toBeNull();
    await api.datasets.create({ name: "x" });
    expect(headersOf(fn, 1).get(CSRF_HEADER)).toBe("from-login");
    mockFetch(204, null);
    await api.auth.logout();
    const after = mockFetch(201, {});
    await api.datasets.create({ name: "y" });
    expect(headersOf(after).get(CSRF_HEADER)).toBeNull();
  });
});

describe("apiErrorFrom", () => {
  it.each([
    [413, "<html>Request Entity Too Large</html>", "The upload is larger than the server accepts."],
    [422, JSON.stringify({ detail: [{ loc: ["body", "name"], msg: "Field required" }] }), "Field required"],
    [404, JSON.stringify({ detail: "Not Found" }), "Not Found"],
    [502, "", "The server answered with HTTP 502."],
  ])("status %d body %s → %s", (status, body, detail) => {
    const e = apiErrorFrom(status, body);
    expect(e.status).toBe(status);
    expect(e.detail).toBe(detail);
  });

  it("errorMessage", () => {
    expect(errorMessage(new ApiError(400, "bad", "Nope"))).toBe("Nope");
    expect(errorMessage("weird")).toBe("Something went wrong.");
  });
});

describe("query client error policy", () => {
  it("does not retry client errors", () => {
    expect(shouldRetry(0, new ApiError(404, "not_found", "x"))).toBe(false);
    expect(shouldRetry(0, new ApiError(503, "unavailable", "x"))).toBe(true);
    expect(shouldRetry(2, new NetworkError())).toBe(false);
  });

  it("calls onUnauthorized for a 401 from a query", async () => {
    const onUnauthorized = vi.fn();
    const qc = createQueryClient(onUnauthorized);
    await qc
      .query({ queryKey: ["x"], queryFn: () => Promise.reject(new ApiError(401, "unauthorized", "Log in")) })
      .catch(() => undefined);
    expect(onUnauthorized).toHaveBeenCalledTimes(1);
  });

  it("ignores other errors", async () => {
    const onUnauthorized = vi.fn();
    const qc = createQueryClient(onUnauthorized);
    await qc
      .query({ queryKey: ["x"], queryFn: () => Promise.reject(new ApiError(403, "forbidden", "No")) })
      .catch(() => undefined);
    expect(onUnauthorized).not.toHaveBeenCalled();
  });

  it("leaves a 401 of an explicit auth attempt (wrong password) to the form", async () => {
    const onUnauthorized = vi.fn();
    const qc = createQueryClient(onUnauthorized);
    const m = qc.getMutationCache().build(qc, {
      mutationFn: () => Promise.reject(new ApiError(401, "invalid_credentials", "Wrong username or password")),
      meta: { authAttempt: true },
    });
    await m.execute(undefined).catch(() => undefined);
    expect(onUnauthorized).not.toHaveBeenCalled();
    const m2 = qc.getMutationCache().build(qc, {
      mutationFn: () => Promise.reject(new ApiError(401, "unauthorized", "Session expired")),
    });
    await m2.execute(undefined).catch(() => undefined);
    expect(onUnauthorized).toHaveBeenCalledTimes(1);
  });
});
