// @vitest-environment jsdom
import { QueryClientProvider } from "@tanstack/react-query";
import { cleanup, render, screen, waitFor } from "@testing-library/react";
import userEvent from "@testing-library/user-event";
import { afterEach, describe, expect, it, vi } from "vitest";
import { createQueryClient } from "../../api/queryClient";
import { NewDatasetForm } from "./NewDatasetForm";

afterEach(() => {
  cleanup();
  vi.unstubAllGlobals();
});

const json = (status: number, body: unknown) =>
  new Response(JSON.stringify(body), { status, headers: { "Content-Type": "application/json" } });

function renderForm() {
  render(
    <QueryClientProvider client={createQueryClient(vi.fn())}>
      <NewDatasetForm />
    </QueryClientProvider>,
  );
  return screen.getByLabelText<HTMLInputElement>("Dataset name");
}

describe("NewDatasetForm", () => {
  it("clears the name once the dataset is created", async () => {
    vi.stubGlobal(
      "fetch",
      vi.fn(() => Promise.resolve(json(201, { id: 1, name: "davis", created_at: "2026-12-13T00:00:00Z" }))),
    );
    const input = renderForm();
    const user = userEvent.setup();
    await user.type(input, "davis");
    await user.click(screen.getByRole("button", { name: "New dataset" }));
    await waitFor(() => expect(input.value).toBe(""));
  });

  it("keeps a name typed while the creation was still on its way", async () => {
    let answer: (r: Response) => void = () => undefined;
    vi.stubGlobal(
      "fetch",
      vi.fn((url: string) =>
        url === "/api/datasets" ? new Promise<Response>((resolve) => (answer = resolve)) : Promise.resolve(json(200, [])),
      ),
    );
    const input = renderForm();
    const user = userEvent.setup();
    await user.type(input, "first");
    await user.click(screen.getByRole("button", { name: "New dataset" }));
    await user.clear(input);
    await user.type(input, "second");
    answer(json(201, { id: 1, name: "first", created_at: "2026-12-13T00:00:00Z" }));
    await waitFor(() => expect(screen.getByRole("button", { name: "New dataset" })).toHaveProperty("disabled", false));
    expect(input.value).toBe("second");
  });
});
