// @vitest-environment jsdom
import { QueryClientProvider } from "@tanstack/react-query";
import { cleanup, render, screen } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { afterEach, describe, expect, it, vi } from "vitest";
import { RouterProvider, createMemoryRouter } from "react-router";
import { createQueryClient } from "../api/queryClient";
import { LoginPage } from "./LoginPage";

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

function renderLogin(initial = "/login") {
  const onUnauthorized = vi.fn();
  const qc = createQueryClient(onUnauthorized);
  const router = createMemoryRouter(
    [
      { path: "/login", element: <LoginPage /> },
      { path: "/", element: <p>home page</p> },
      { path: "/videos/:id", element: <p>video page</p> },
    ],
    { initialEntries: [initial] },
  );
  render(
    <QueryClientProvider client={qc}>
      <RouterProvider router={router} />
    </QueryClientProvider>,
  );
  return { router, onUnauthorized };
}

const json = (status: number, body: unknown) =>
  Promise.resolve(new Response(JSON.stringify(body), { status, headers: { "Content-Type": "application/json" } }));

describe("LoginPage", () => {
  it("shows the server's error detail on bad credentials, without redirecting", async () => {
    const fetch = vi.fn(() => json(401, { error: "invalid_credentials", detail: "Wrong username or password." }));
    vi.stubGlobal("fetch", fetch);
    const { onUnauthorized } = renderLogin();
    const user = userEvent.setup();
    await user.type(screen.getByLabelText("Username"), "admin");
    await user.type(screen.getByLabelText("Password"), "nope");
    await user.click(screen.getByRole("button", { name: "Log in" }));
    expect(await screen.findByRole("alert")).toHaveProperty("textContent", "Wrong username or password.");
    expect(onUnauthorized).not.toHaveBeenCalled();
    const [url, init] = fetch.mock.calls[0] as unknown as [string, RequestInit];
    expect(url).toBe("/api/auth/login");
    expect(JSON.parse(init.body as string)).toEqual({ username: "admin", password: "nope" });
  });

  it("goes to `next` after logging in", async () => {
    vi.stubGlobal(
      "fetch",
      vi.fn(() =>
        json(200, { user: { id: 1, username: "admin", role: "admin", display_name: "Admin" }, csrf_token: "t" }),
      ),
    );
    const { router } = renderLogin("/login?next=%2Fvideos%2F3");
    const user = userEvent.setup();
    await user.type(screen.getByLabelText("Username"), "admin");
    await user.type(screen.getByLabelText("Password"), "pw");
    await user.click(screen.getByRole("button", { name: "Log in" }));
    expect(await screen.findByText("video page")).toBeTruthy();
    expect(router.state.location.pathname).toBe("/videos/3");
  });

  it("never follows an off-site `next`", async () => {
    vi.stubGlobal(
      "fetch",
      vi.fn(() =>
        json(200, { user: { id: 1, username: "admin", role: "admin", display_name: "Admin" }, csrf_token: "t" }),
      ),
    );
    const { router } = renderLogin("/login?next=%2F%2Fevil.example");
    const user = userEvent.setup();
    await user.type(screen.getByLabelText("Username"), "a");
    await user.type(screen.getByLabelText("Password"), "b");
    await user.click(screen.getByRole("button", { name: "Log in" }));
    expect(await screen.findByText("home page")).toBeTruthy();
    expect(router.state.location.pathname).toBe("/");
  });
});
