import { describe, expect, it, vi } from "vitest";
import { ApiError, NetworkError } from "../api/errors";
import type { Assignment } from "../api/phase1Api";
import { bootWork, type BootDeps } from "./boot";
import type { LastAssignment } from "./memory";

const assignment = (id: number, extra: Partial<Assignment> = {}): Assignment => ({
  id,
  task_id: 1,
  campaign: { id: 3, name: "c", status: "active" },
  video: { id: 1, width: 64, height: 48, num_frames: 10, fps: 10 },
  query: { frame: 0, x: 1.5, y: 1.5, bbox: null },
  frames: [1, 2, 3],
  answers: [],
  expires_at: "2030-01-01T00:00:00Z",
  lease_seconds: 1800,
  submitted: false,
  segment_index: 0,
  segment_count: 1,
  completion_code: null,
  redirect_url: null,
  ...extra,
});

const session = { user: { id: 9, username: null, role: "worker" as const, display_name: "mturk:W1" }, csrf_token: "t" };

function deps(overrides: Partial<BootDeps> = {}, last: LastAssignment | null = null) {
  const store = new Map<string, LastAssignment>();
  if (last) store.set("3", last);
  const d: BootDeps = {
    me: vi.fn(() => Promise.resolve(session)),
    get: vi.fn((id: number) => Promise.resolve(assignment(id))),
    next: vi.fn(() => Promise.resolve(assignment(11))),
    loadLast: (cid) => store.get(String(cid)) ?? null,
    saveLast: (cid, l) => store.set(String(cid), l),
    ...overrides,
  };
  return { d, store };
}

const lastOf = (a: Assignment, extra: Partial<LastAssignment> = {}): LastAssignment => ({
  assignment: a,
  platformAssignment: "A1",
  completion: null,
  user: { id: 9, display_name: "mturk:W1" },
  ...extra,
});

describe("bootWork", () => {
  it("starts (or resumes) the server's next assignment and remembers it", async () => {
    const { d, store } = deps();
    const s = await bootWork(3, "A1", d);
    expect(s).toMatchObject({ kind: "task", offline: false, assignment: { id: 11 } });
    expect(store.get("3")).toMatchObject({ platformAssignment: "A1", completion: null, assignment: { id: 11 } });
  });

  it("after submitting, a reload shows the completion code again instead of new work", async () => {
    const { d } = deps({ get: () => Promise.resolve(assignment(11, { submitted: true, completion_code: "C0DE" })) }, lastOf(assignment(11)));
    expect(await bootWork(3, "A1", d)).toMatchObject({ kind: "done", code: "C0DE" });
    expect(d.next).not.toHaveBeenCalled();
    // a new HIT (another platform assignment) is new work
    expect(await bootWork(3, "A2", d)).toMatchObject({ kind: "task" });
    // and so is "label another part"
    const again = deps({}, lastOf(assignment(11), { completion: { code: "C0DE", redirectUrl: null } }));
    expect(await bootWork(3, "A1", again.d, { another: true })).toMatchObject({ kind: "task", assignment: { id: 11 } });
  });

  it("offline: falls back to the remembered assignment (same platform assignment only)", async () => {
    const offline = { me: () => Promise.reject(new NetworkError()) };
    const remembered = lastOf(assignment(11, { answers: [{ frame: 1, visible: false, x: null, y: null }] }));
    expect(await bootWork(3, "A1", deps(offline, remembered).d)).toMatchObject({
      kind: "task",
      offline: true,
      assignment: { id: 11, answers: [{ frame: 1 }] },
    });
    expect(await bootWork(3, "A2", deps(offline, remembered).d)).toEqual({ kind: "offline" });
    expect(await bootWork(3, "A1", deps(offline).d)).toEqual({ kind: "offline" });
    const submitted = lastOf(assignment(11), { completion: { code: "C0DE", redirectUrl: null } });
    expect(await bootWork(3, "A1", deps(offline, submitted).d)).toMatchObject({ kind: "done", code: "C0DE", platformPosted: false });
    // once the MTurk form went out, a reload must not post it again
    const posted = lastOf(assignment(11), { completion: { code: "C0DE", redirectUrl: null }, mturkPosted: true });
    expect(await bootWork(3, "A1", deps({}, posted).d)).toMatchObject({ kind: "done", platformPosted: true });
  });

  it("says so when there is no work left, the campaign is paused, or the session is gone", async () => {
    expect(await bootWork(3, null, deps({ next: () => Promise.resolve(undefined) }).d)).toMatchObject({ kind: "none" });
    const paused = deps({ next: () => Promise.reject(new ApiError(409, "paused", "this campaign is paused")) });
    expect(await bootWork(3, null, paused.d)).toMatchObject({ kind: "paused", message: "this campaign is paused" });
    const closed = deps({ next: () => Promise.reject(new ApiError(409, "closed", "this campaign has ended")) });
    expect(await bootWork(3, null, closed.d)).toMatchObject({ kind: "closed", message: "this campaign has ended" });
    const gone = deps({ me: () => Promise.reject(new ApiError(401, "unauthorized", "log in")) });
    expect(await bootWork(3, null, gone.d)).toEqual({ kind: "signed-out" });
  });

  it("does not reuse another person's remembered assignment on a shared computer", async () => {
    const other = lastOf(assignment(5), { user: { id: 1, display_name: "someone" } });
    const { d } = deps({}, other);
    expect(await bootWork(3, "A1", d)).toMatchObject({ kind: "task", assignment: { id: 11 } });
    expect(d.get).not.toHaveBeenCalled();
  });
});
