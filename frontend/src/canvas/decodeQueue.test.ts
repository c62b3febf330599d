import { describe, expect, it } from "vitest";
import { DecodeQueue, type DecodeJob } from "./decodeQueue";

/** A decoder whose calls finish when the test says so. */
function manualDecoder() {
  const calls: { input: string; finish: (ok: boolean) => void }[] = [];
  const decode = (input: string) =>
    new Promise<string>((resolve, reject) => {
      calls.push({
        input,
        finish: (ok) => {
          if (ok) resolve(`decoded ${input}`);
          else reject(new Error(`bad ${input}`));
        },
      });
    });
  return { calls, decode };
}

const settle = () => new Promise((resolve) => setTimeout(resolve, 0));

function job(input: string, log: string[], cancelled = () => false): DecodeJob<string, string> {
  return {
    input,
    cancelled,
    done: (r) => {
      log.push("output" in r ? r.output : "error" in r ? `error ${(r.error as Error).message}` : `cancelled ${input}`);
    },
  };
}

describe("DecodeQueue", () => {
  it("decodes one job at a time, the lowest id first among those waiting", async () => {
    const { calls, decode } = manualDecoder();
    const q = new DecodeQueue(decode);
    const log: string[] = [];
    q.add(5, job("five", log));
    q.add(9, job("nine", log));
    q.add(2, job("two", log));
    q.add(7, job("seven", log));
    expect(calls.map((c) => c.input)).toEqual(["five"]); // the first to arrive starts at once
    expect(q.pending).toBe(3);
    calls[0]?.finish(true);
    await settle();
    expect(calls.map((c) => c.input)).toEqual(["five", "two"]);
    calls[1]?.finish(true);
    await settle();
    calls[2]?.finish(false);
    await settle();
    calls[3]?.finish(true);
    await settle();
    expect(calls.map((c) => c.input)).toEqual(["five", "two", "seven", "nine"]);
    expect(log).toEqual(["decoded five", "decoded two", "error bad seven", "decoded nine"]);
    expect(q.pending).toBe(0);
  });

  it("never decodes a job cancelled while it waited, and goes on with the next", async () => {
    const { calls, decode } = manualDecoder();
    const q = new DecodeQueue(decode);
    const log: string[] = [];
    let stale = false;
    q.add(1, job("one", log));
    q.add(2, job("two", log, () => stale));
    q.add(3, job("three", log));
    stale = true;
    calls[0]?.finish(true);
    await settle();
    expect(calls.map((c) => c.input)).toEqual(["one", "three"]);
    expect(log).toEqual(["decoded one", "cancelled two"]);
  });

  it("runs as many decodes at once as it has slots", async () => {
    const { calls, decode } = manualDecoder();
    const q = new DecodeQueue(decode, 2);
    const log: string[] = [];
    for (const [id, name] of [[1, "a"], [2, "b"], [3, "c"]] as const) q.add(id, job(name, log));
    expect(calls.map((c) => c.input)).toEqual(["a", "b"]);
    calls[1]?.finish(true);
    await settle();
    expect(calls.map((c) => c.input)).toEqual(["a", "b", "c"]);
  });
});
