import { describe, expect, it, vi } from "vitest";
import { Outbox, outboxStorageKey, newIdempotencyKey, type KeyValueStorage, type OutboxEntry } from "./outbox";
import { OutboxSender, statusText, type Failure, type SaveStatus, type SendResult, type Timers } from "./sender";

/** Web Storage stand-in whose contents outlive any Outbox built on it (a "reload"). */
class MemoryStorage implements KeyValueStorage {
  readonly data = new Map<string, string>();
  getItem(k: string) {
    return this.data.get(k) ?? null;
  }
  setItem(k: string, v: string) {
    this.data.set(k, v);
  }
  removeItem(k: string) {
    this.data.delete(k);
  }
}

function keys() {
  let n = 0;
  return () => `key-${String(++n).padStart(4, "0")}`;
}

const visible = (frame: number, x = 10.5, y = 20.5) => ({ frame, visible: true, x, y });
const hidden = (frame: number) => ({ frame, visible: false, x: null, y: null });

describe("Outbox", () => {
  it("gives every answer a fresh idempotency key and keeps them in order", () => {
    const box = new Outbox(new MemoryStorage(), 7, { newKey: keys(), now: () => 1000 });
    box.enqueue(visible(3));
    box.enqueue(hidden(4));
    box.enqueue(visible(5, 1.5, 2.5));
    expect(box.pending.map((e) => [e.key, e.frame])).toEqual([
      ["key-0001", 3],
      ["key-0002", 4],
      ["key-0003", 5],
    ]);
    expect(box.pending[1]).toMatchObject({ visible: false, x: null, y: null, at: 1000 });
  });

  it("keeps one entry per frame: the latest answer wins and moves to the back", () => {
    const box = new Outbox(new MemoryStorage(), 7, { newKey: keys() });
    box.enqueue(visible(3, 1.5, 1.5));
    box.enqueue(visible(4));
    box.enqueue(visible(3, 9.5, 9.5)); // the worker moved the point on frame 3
    expect(box.pending.map((e) => [e.frame, e.x, e.key])).toEqual([
      [4, 10.5, "key-0002"],
      [3, 9.5, "key-0003"],
    ]);
  });

  it("drops x and y of a hidden answer", () => {
    const box = new Outbox(new MemoryStorage(), 1, { newKey: keys() });
    expect(box.enqueue({ frame: 2, visible: false, x: 5, y: 6 })).toMatchObject({ x: null, y: null });
  });

  it("survives a reload through the storage, per assignment", () => {
    const storage = new MemoryStorage();
    const a = new Outbox(storage, 7, { newKey: keys() });
    a.enqueue(visible(3));
    a.enqueue(hidden(4));
    new Outbox(storage, 8, { newKey: keys() }).enqueue(visible(9));

    const reloaded = new Outbox(storage, 7);
    expect(reloaded.pending).toEqual(a.pending);
    expect(new Outbox(storage, 8).pending.map((e) => e.frame)).toEqual([9]);
    expect(new Outbox(storage, 9).isEmpty).toBe(true);
  });

  it("forgets acknowledged entries in storage too, and removes the key when empty", () => {
    const storage = new MemoryStorage();
    const box = new Outbox(storage, 7, { newKey: keys() });
    box.enqueue(visible(3));
    box.enqueue(visible(4));
    box.ack(box.take(1).map((e) => e.key));
    expect(new Outbox(storage, 7).pending.map((e) => e.frame)).toEqual([4]);
    box.ack(box.take(10).map((e) => e.key));
    expect(storage.data.has(outboxStorageKey(7))).toBe(false);
  });

  it("take() hands out each entry once until it is released", () => {
    const box = new Outbox(new MemoryStorage(), 7, { newKey: keys() });
    for (const f of [1, 2, 3]) box.enqueue(visible(f));
    expect(box.take(2).map((e) => e.frame)).toEqual([1, 2]);
    expect(box.take(2).map((e) => e.frame)).toEqual([3]);
    expect(box.take(2)).toEqual([]);
    box.release(["key-0001"]);
    expect(box.take(5).map((e) => e.frame)).toEqual([1]);
  });

  it("a newer answer replaces an in-flight one, which is not resent after a failure", () => {
    const box = new Outbox(new MemoryStorage(), 7, { newKey: keys() });
    box.enqueue(visible(3, 1.5, 1.5));
    const inFlight = box.take(10);
    box.enqueue(visible(3, 2.5, 2.5));
    expect(box.hasInFlight).toBe(true);
    box.release(inFlight.map((e) => e.key));
    expect(box.take(10).map((e) => [e.key, e.x])).toEqual([["key-0002", 2.5]]);
  });

  it("tolerates garbage and duplicate frames in storage", () => {
    const storage = new MemoryStorage();
    storage.setItem(outboxStorageKey(1), "{not json");
    expect(new Outbox(storage, 1).isEmpty).toBe(true);
    const e = (frame: number, key: string): OutboxEntry => ({ frame, key, visible: true, x: 1, y: 1, at: 1 });
    storage.setItem(outboxStorageKey(2), JSON.stringify([e(1, "aaaaaaaa"), { nope: 1 }, e(2, "bbbbbbbb"), e(1, "cccccccc")]));
    expect(new Outbox(storage, 2).pending.map((x) => x.key)).toEqual(["bbbbbbbb", "cccccccc"]);
  });

  it("keeps working in memory when storage throws", () => {
    const broken: KeyValueStorage = {
      getItem: () => {
        throw new Error("denied");
      },
      setItem: () => {
        throw new Error("quota");
      },
      removeItem: () => undefined,
    };
    const box = new Outbox(broken, 1, { newKey: keys() });
    box.enqueue(visible(1));
    expect(box.size).toBe(1);
  });

  it("makes keys the server accepts (8–64 chars), all different", () => {
    const seen = new Set(Array.from({ length: 200 }, newIdempotencyKey));
    expect(seen.size).toBe(200);
    for (const k of seen) expect(k.length).toBeGreaterThanOrEqual(8);
    for (const k of seen) expect(k.length).toBeLessThanOrEqual(64);
  });
});

/** Timers driven by hand: run() fires what is due at `now`. */
class FakeTimers implements Timers {
  now = 0;
  private next = 1;
  private readonly jobs = new Map<number, { at: number; fn: () => void; every?: number }>();
  setTimeout(fn: () => void, ms: number) {
    const id = this.next++;
    this.jobs.set(id, { at: this.now + ms, fn });
    return id;
  }
  clearTimeout(h: unknown) {
    this.jobs.delete(h as number);
  }
  setInterval(fn: () => void, ms: number) {
    const id = this.next++;
    this.jobs.set(id, { at: this.now + ms, fn, every: ms });
    return id;
  }
  clearInterval(h: unknown) {
    this.jobs.delete(h as number);
  }
  pendingDelays(): number[] {
    return [...this.jobs.values()].filter((j) => j.every === undefined).map((j) => j.at - this.now);
  }
  async advance(ms: number) {
    this.now += ms;
    for (const [id, job] of [...this.jobs]) {
      if (job.at > this.now) continue;
      if (job.every === undefined) this.jobs.delete(id);
      else job.at += job.every;
      job.fn();
    }
    await settle();
  }
}

const settle = async () => {
  for (let i = 0; i < 10; i++) await Promise.resolve();
};

class Offline extends Error {}
class Submitted extends Error {}
class Refused extends Error {}

/** A server stand-in: stores answers by idempotency key, newest id last, like the backend. */
function fakeServer() {
  const rows: { key: string; frame: number; x: number | null }[] = [];
  let failNext: Error[] = [];
  const requests: string[][] = [];
  const send = vi.fn((batch: OutboxEntry[]): Promise<SendResult> => {
    requests.push(batch.map((e) => e.key));
    const err = failNext.shift();
    if (err !== undefined) return Promise.reject(err);
    for (const e of batch) if (!rows.some((r) => r.key === e.key)) rows.push({ key: e.key, frame: e.frame, x: e.x });
    return Promise.resolve({ saved: batch.map((e) => e.key), leaseActive: true });
  });
  const latest = () => {
    const m = new Map<number, number | null>();
    for (const r of rows) m.set(r.frame, r.x);
    return m;
  };
  return {
    rows,
    requests,
    send,
    latest,
    failWith: (...errs: Error[]) => {
      failNext = errs;
    },
  };
}

const classify = (err: unknown): Failure => {
  if (err instanceof Offline) return { kind: "offline" };
  if (err instanceof Submitted) return { kind: "stop", message: "This segment is submitted." };
  if (err instanceof Refused) return { kind: "drop", message: "The server refused an answer." };
  return { kind: "retry", message: "Server error" };
};

function setup(options: { online?: () => boolean; storage?: MemoryStorage } = {}) {
  const storage = options.storage ?? new MemoryStorage();
  const outbox = new Outbox(storage, 42, { newKey: keys() });
  const server = fakeServer();
  const timers = new FakeTimers();
  const statuses: SaveStatus[] = [];
  const sender = new OutboxSender({
    outbox,
    send: server.send,
    classify,
    timers,
    isOnline: options.online,
    onStatus: (s) => statuses.push(s),
    batchSize: 2,
    periodMs: 5000,
  });
  return { storage, outbox, server, timers, statuses, sender };
}

describe("OutboxSender", () => {
  it("sends at once, in order, a batch at a time, one request in flight", async () => {
    const { outbox, server, sender, statuses } = setup();
    for (const f of [1, 2, 3]) outbox.enqueue(visible(f));
    sender.start();
    void sender.flush(); // a second flush while one runs shares it
    await settle();
    expect(server.requests).toEqual([["key-0001", "key-0002"], ["key-0003"]]);
    expect(outbox.isEmpty).toBe(true);
    expect(statuses.at(-1)).toEqual({ state: "saved", pending: 0 });
    expect(statuses.some((s) => s.state === "saving")).toBe(true);
  });

  it("offline: keeps the answers, says how many are pending, retries with backoff", async () => {
    const { outbox, server, sender, timers } = setup();
    sender.start();
    server.failWith(new Offline(), new Offline());
    outbox.enqueue(visible(1));
    void sender.flush();
    await settle();
    expect(sender.status).toEqual({ state: "offline", pending: 1 });
    expect(statusText(sender.status)).toBe("Offline — 1 pending");
    expect(timers.pendingDelays()).toEqual([500]);
    await timers.advance(500); // fails again → next delay doubles
    expect(timers.pendingDelays()).toEqual([1000]);
    outbox.enqueue(hidden(2));
    expect(statusText(sender.status)).toBe("Offline — 2 pending");
    await timers.advance(1000);
    expect(sender.status.state).toBe("saved");
    expect([...server.latest().keys()]).toEqual([1, 2]);
  });

  it("does not try at once while the browser says it is offline, and flushes when `online` fires", async () => {
    let online = false;
    const { server, sender } = setup({ online: () => online });
    sender.start();
    sender.enqueue(visible(1));
    await settle();
    expect(server.send).not.toHaveBeenCalled();
    expect(sender.status.state).toBe("offline");
    online = true;
    sender.online();
    await settle();
    expect(server.send).toHaveBeenCalledTimes(1);
    expect(sender.status.state).toBe("saved");
  });

  it("retries anyway when navigator.onLine says offline but the network works", async () => {
    const { outbox, server, sender, timers } = setup({ online: () => false });
    sender.start();
    sender.enqueue(visible(1));
    await settle();
    expect(server.send).not.toHaveBeenCalled();
    await timers.advance(500);
    expect(server.send).toHaveBeenCalledTimes(1);
    expect(outbox.isEmpty).toBe(true);
    expect(sender.status.state).toBe("saved");
  });

  it("a resent answer is stored once (idempotency keys), and the latest per frame wins", async () => {
    const { outbox, server, sender, timers } = setup();
    sender.start();
    outbox.enqueue(visible(1, 1.5));
    // The request reaches the server but the answer is lost: the client sees a failure.
    server.send.mockImplementationOnce((batch: OutboxEntry[]) => {
      for (const e of batch) server.rows.push({ key: e.key, frame: e.frame, x: e.x });
      return Promise.reject(new Offline());
    });
    void sender.flush();
    await settle();
    await timers.advance(500);
    expect(server.rows.map((r) => r.key)).toEqual(["key-0001"]); // resent, stored once
    outbox.enqueue(visible(1, 7.5)); // moved the point
    await settle();
    void sender.flush();
    await settle();
    expect(server.latest().get(1)).toBe(7.5);
  });

  it("pending answers survive a reload and go out from the new page", async () => {
    const storage = new MemoryStorage();
    const first = setup({ storage, online: () => false });
    first.sender.start();
    first.outbox.enqueue(visible(1));
    first.outbox.enqueue(hidden(2));
    first.sender.dispose(); // the page goes away

    const second = setup({ storage });
    expect(second.outbox.size).toBe(2);
    second.sender.start();
    await settle();
    expect(second.server.requests).toEqual([["key-0001", "key-0002"]]);
    expect(storage.data.size).toBe(0);
  });

  it("stops for good when the segment is closed, and drops answers the server refuses", async () => {
    const a = setup();
    a.sender.start();
    a.server.failWith(new Refused());
    a.outbox.enqueue(visible(1));
    a.outbox.enqueue(visible(2));
    a.outbox.enqueue(visible(3));
    void a.sender.flush();
    await settle();
    // the refused batch (1, 2) is dropped, the rest goes on
    expect(a.server.requests).toEqual([["key-0001", "key-0002"], ["key-0003"]]);
    expect(a.outbox.isEmpty).toBe(true);

    const b = setup();
    b.sender.start();
    b.server.failWith(new Submitted());
    b.outbox.enqueue(visible(1));
    void b.sender.flush();
    await settle();
    expect(b.sender.isStopped).toBe(true);
    expect(b.sender.status).toMatchObject({ state: "error", pending: 1 });
    await b.timers.advance(60_000);
    expect(b.server.send).toHaveBeenCalledTimes(1);
  });

  it("the periodic tick flushes what is left", async () => {
    const { outbox, server, sender, timers } = setup();
    sender.start();
    await settle();
    // enqueue without notifying the sender (as if the notification was lost)
    outbox.enqueue(visible(1));
    expect(server.send).not.toHaveBeenCalled();
    await timers.advance(5000);
    expect(server.send).toHaveBeenCalledTimes(1);
  });

  it("reports a lease that is no longer active", async () => {
    const { outbox, server } = setup();
    const onLeaseInactive = vi.fn();
    server.send.mockResolvedValueOnce({ saved: ["key-0001"], leaseActive: false });
    const sender = new OutboxSender({ outbox, send: server.send, classify, onLeaseInactive, timers: new FakeTimers() });
    outbox.enqueue(visible(1));
    await sender.flush();
    expect(onLeaseInactive).toHaveBeenCalledTimes(1);
    expect(outbox.isEmpty).toBe(true);
  });
});
