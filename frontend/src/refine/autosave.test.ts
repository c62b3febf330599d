import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { ApiError, NetworkError } from "../api/errors";
import type { RevisionSave, SavedRevision } from "../api/refineApi";
import { RefineAutosave, editedFrames } from "./autosave";
import { DraftStore, decodePoints, encodePoints, type Draft } from "./draft";
import type { WirePoint } from "./trackEditor";

function memoryStorage() {
  const m = new Map<string, string>();
  return {
    getItem: (k: string) => m.get(k) ?? null,
    setItem: (k: string, v: string) => void m.set(k, v),
    removeItem: (k: string) => void m.delete(k),
    key: (i: number) => [...m.keys()][i] ?? null,
    get length() {
      return m.size;
    },
  };
}

const base: WirePoint[] = [
  [1, 1, true],
  [2, 2, true],
  [3, 3, false],
];

function draft(): Draft {
  return { leaseId: 7, editorId: "ed", parentId: 100, base, points: base, provenance: { machine_frames: [], confirmed_frames: [] }, viewed: [], version: 0, savedVersion: 0, updatedAt: 0 };
}

let nextRevision = 200;
function server(fail: (body: RevisionSave) => Error | null = () => null) {
  const calls: RevisionSave[] = [];
  const save = vi.fn(async (body: RevisionSave): Promise<SavedRevision> => {
    calls.push(body);
    const err = fail(body);
    if (err) throw err;
    await Promise.resolve();
    return { revision_id: nextRevision++, parent_id: body.parent_id, created_at: "", viewed_frames: 0, created: true };
  });
  return { calls, save };
}

async function settle(ms = 0) {
  await vi.advanceTimersByTimeAsync(ms);
}

describe("RefineAutosave", () => {
  beforeEach(() => {
    vi.useFakeTimers();
    nextRevision = 200;
  });
  afterEach(() => {
    vi.useRealTimers();
  });

  it("keeps every change locally at once and saves a burst as one revision", async () => {
    const storage = memoryStorage();
    const store = new DraftStore(storage);
    const srv = server();
    const a = new RefineAutosave({ draft: draft(), store, storage, save: srv.save, coalesceMs: 400 });
    a.start();
    a.changed([[1, 1, true], [5, 5, true], [3, 3, false]], [[0, 1]]);
    expect(store.load(7, "ed")?.points[1]).toEqual([5, 5, true]);
    a.changed([[1, 1, true], [6, 5, true], [3, 3, false]], [[0, 2]]);
    expect(srv.calls).toHaveLength(0);
    await settle(400);
    expect(srv.calls).toHaveLength(1);
    expect(srv.calls[0]).toMatchObject({ parent_id: 100, editor_id: "ed", viewed: [[0, 2]], edited_frames: [1] });
    expect(srv.calls[0]?.points[1]).toEqual([6, 5, true]);
    expect(a.status.state).toBe("saved");
    expect(a.hasUnsaved).toBe(false);
    // The next save goes on top of the one just made.
    a.changed([[1, 1, true], [6, 6, true], [3, 3, false]], [[0, 2]]);
    await settle(400);
    expect(srv.calls[1]?.parent_id).toBe(200);
    expect(store.load(7, "ed")?.parentId).toBe(201);
  });

  it("keeps the edit through an outage and sends it once with the same key", async () => {
    const storage = memoryStorage();
    let online = false;
    const srv = server(() => (online ? null : new NetworkError()));
    const a = new RefineAutosave({ draft: draft(), store: new DraftStore(storage), storage, save: srv.save, coalesceMs: 100 });
    a.start();
    a.changed([[1, 1, true], [9, 9, true], [3, 3, false]], []);
    await settle(100);
    expect(a.status.state).toBe("offline");
    const key = srv.calls[0]?.idempotency_key;
    online = true;
    a.sender.online();
    await settle(0);
    expect(a.status.state).toBe("saved");
    expect(srv.calls.filter((c) => c.idempotency_key === key)).toHaveLength(2); // the retry reused the key
  });

  it("survives a reload: a new autosave sends what the old page left", async () => {
    const storage = memoryStorage();
    const store = new DraftStore(storage);
    const dead = server(() => new NetworkError());
    const first = new RefineAutosave({ draft: draft(), store, storage, save: dead.save, coalesceMs: 50 });
    first.start();
    first.changed([[1, 1, true], [4, 4, true], [3, 3, true]], [[0, 2]]);
    await settle(50);
    first.dispose();
    const restored = store.load(7, "ed");
    expect(restored?.version).toBe(1);
    const srv = server();
    const second = new RefineAutosave({ draft: restored ?? draft(), store, storage, save: srv.save });
    second.start();
    await settle(0);
    expect(srv.calls).toHaveLength(1);
    expect(srv.calls[0]?.points[2]).toEqual([3, 3, true]);
    expect(second.hasUnsaved).toBe(false);
  });

  it("stops on a stale parent and resumes on the refiner's choice", async () => {
    const storage = memoryStorage();
    let stale = true;
    const head = { id: 150, phase: 2, author: "bob", created_at: "t" };
    const srv = server(() =>
      stale ? new ApiError(409, "stale_parent", "this track changed", { error: "stale_parent", detail: "x", head }) : null,
    );
    const a = new RefineAutosave({ draft: draft(), store: new DraftStore(storage), storage, save: srv.save, coalesceMs: 10 });
    const seen: (string | null)[] = [];
    a.subscribe(() => seen.push(a.conflict?.head?.author ?? null));
    a.start();
    a.changed([[1, 1, true], [8, 8, true], [3, 3, false]], []);
    await settle(10);
    expect(a.conflict?.head).toEqual(head);
    expect(a.status.state).toBe("error");
    expect(seen).toContain("bob");
    stale = false;
    a.keepMine(150);
    await settle(0);
    expect(srv.calls.at(-1)?.parent_id).toBe(150);
    expect(a.conflict).toBeNull();
    expect(a.status.state).toBe("saved");
  });

  it("takes the server's head and forgets its own pending save", async () => {
    const storage = memoryStorage();
    const srv = server(() => new ApiError(409, "stale_parent", "changed", { head: null }));
    const a = new RefineAutosave({ draft: draft(), store: new DraftStore(storage), storage, save: srv.save, coalesceMs: 10 });
    a.start();
    a.changed([[1, 1, true], [8, 8, true], [3, 3, false]], []);
    await settle(10);
    const theirs: WirePoint[] = [[1, 1, true], [7, 7, true], [3, 3, true]];
    a.takeTheirs(150, theirs);
    await settle(1000);
    expect(srv.calls).toHaveLength(1);
    expect(a.outbox.isEmpty).toBe(true);
    expect(a.draft.points).toEqual(theirs);
    expect(a.hasUnsaved).toBe(false);
  });

  it("drops a save the server refuses as bad, and says why", async () => {
    const storage = memoryStorage();
    const srv = server(() => new ApiError(400, "invalid_points", "frame 2: outside the frame"));
    const a = new RefineAutosave({ draft: draft(), store: new DraftStore(storage), storage, save: srv.save, coalesceMs: 10 });
    a.start();
    a.changed(base, []);
    await settle(10);
    expect(a.outbox.isEmpty).toBe(true);
  });
});

describe("draft encoding", () => {
  it("round-trips float32 points exactly", () => {
    const pts: WirePoint[] = [
      [0, 0, false],
      [1919.99609375, 1079.5, true],
      [Math.fround(123.456), Math.fround(7.89), true],
    ];
    expect(decodePoints(encodePoints(pts))).toEqual(pts);
  });

  it("finds the frames that differ from the base", () => {
    expect(editedFrames(base, [[1, 1, true], [2, 2, false], [3, 3.5, false]])).toEqual([1, 2]);
  });
});

describe("provenance in the draft and the save", () => {
  beforeEach(() => {
    vi.useFakeTimers();
  });
  afterEach(() => {
    vi.useRealTimers();
  });

  it("sends machine_frames / confirmed_frames and keeps the not-filled marks in the draft only", async () => {
    const storage = memoryStorage();
    const store = new DraftStore(storage);
    const srv = server();
    const a = new RefineAutosave({ draft: draft(), store, storage, save: srv.save, coalesceMs: 50 });
    a.start();
    a.changed([[1, 1, true], [5, 5, true], [3, 3, false]], [], { machine_frames: [1], confirmed_frames: [2], not_filled: [0] });
    expect(store.load(7, "ed")?.provenance).toEqual({ machine_frames: [1], confirmed_frames: [2], not_filled: [0] });
    await settle(50);
    expect(srv.calls[0]).toMatchObject({ machine_frames: [1], confirmed_frames: [2] });
    expect(srv.calls[0]).not.toHaveProperty("not_filled");
    a.takeTheirs(300, base, { machine_frames: [], confirmed_frames: [1] });
    expect(store.load(7, "ed")?.provenance).toEqual({ machine_frames: [], confirmed_frames: [1], not_filled: [] });
  });

  it("reads a draft written before assist as all human", () => {
    const storage = memoryStorage();
    const { provenance: _dropped, ...old } = draft();
    storage.setItem("tracklabel:refine:draft:7:ed", JSON.stringify({ ...old, base: encodePoints(base), points: encodePoints(base) }));
    expect(new DraftStore(storage).load(7, "ed")?.provenance).toEqual({ machine_frames: [], confirmed_frames: [], not_filled: [] });
  });
});
