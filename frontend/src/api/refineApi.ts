import { request } from "./client";

/** Wire types and calls of phase 2/3 refinement and review (backend api/refine.py). */

export type WirePoint = readonly [number, number, boolean];
export type ViewedRange = readonly [number, number];

export interface RefineVideo {
  id: number;
  name: string;
  width: number;
  height: number;
  num_frames: number;
  fps: number;
}

export interface RefineQuery {
  id: number;
  kind: string;
  frame: number;
  x: number;
  y: number;
  bbox: readonly number[] | null;
}

export interface ReviewNote {
  comment: string;
  reviewer: string | null;
  created_at: string;
}

export interface RefineAssignment {
  id: number;
  task_id: number;
  track_id: number;
  phase: number;
  queue: { [key: string]: number | string | boolean };
  video: RefineVideo;
  query: RefineQuery;
  base_revision_id: number;
  head_revision_id: number;
  points: WirePoint[];
  /** The head's provenance: unconfirmed and confirmed assist proposals (the rest is human). */
  machine_frames: number[];
  confirmed_frames: number[];
  viewed: ViewedRange[];
  phase1_spread: (number | null)[] | null;
  phase1_answers: number[] | null;
  review: ReviewNote | null;
  submitted: boolean;
  expires_at: string;
  lease_seconds: number;
}

export interface RevisionSave {
  idempotency_key: string;
  parent_id: number;
  editor_id: string;
  points: [number | null, number | null, boolean][];
  viewed: [number, number][];
  edited_frames: number[];
  machine_frames: number[];
  confirmed_frames: number[];
}

export type AssistMode = "linear" | "flow";

export interface AssistBody {
  keyframes: { frame: number; x: number; y: number; visible: boolean }[];
  start: number;
  end: number;
  mode: AssistMode;
}

export interface AssistAnswer {
  start: number;
  end: number;
  mode: AssistMode;
  frames: { frame: number; x: number | null; y: number | null; status: "keyframe" | "proposed" | "uncertain" | "not_filled" }[];
  not_filled: { start: number; end: number; reason: string }[];
  seconds: number;
}

export interface SavedRevision {
  revision_id: number;
  parent_id: number | null;
  created_at: string;
  viewed_frames: number;
  created: boolean;
}

export interface HeadInfo {
  id: number;
  phase: number;
  author: string | null;
  created_at: string;
}

export interface HomeItem {
  lease_id: number | null;
  task_id: number;
  queue_id: number;
  queue_name: string;
  track_id: number;
  video_id: number;
  video_name: string;
  query_frame: number;
  phase: number;
  state: "active" | "expired" | "submitted" | "returned";
  comment: string | null;
  updated_at: string;
}

export interface QueueAvailability {
  queue_id: number;
  name: string;
  status: string;
  available: number;
}

export interface RefinerHome {
  items: HomeItem[];
  queues: QueueAvailability[];
}

export interface RefineQueue {
  id: number;
  name: string;
  /** "screening": a candidate refiner's screening on gold (the screenings page). */
  kind: "work" | "screening";
  lease_seconds: number;
  gold_share: number;
  /** Imported gold videos mixed in at the gold share (the queue refines its own copies). */
  gold_video_ids: number[];
  assist_enabled: boolean;
  status: string;
  created_at: string;
  tasks: number;
  open: number;
  active: number;
  done: number;
}

export interface QueueDetail extends RefineQueue {
  videos: {
    video_id: number;
    name: string;
    challenging: boolean;
    tasks: number;
    open: number;
    active: number;
    done: number;
    phase3: number;
    /** A copy of a gold video. */
    gold: boolean;
  }[];
  refiners: { user_id: number; name: string; active: number; submitted: number }[];
  /** What could still let a refiner tell the gold videos apart (size, rate, length, name). */
  gold_warnings: string[];
}

export interface QueueCreate {
  name: string;
  lease_seconds?: number;
  gold_share?: number;
  assist_enabled?: boolean;
  gold_video_ids?: number[];
}

export interface EnqueueBody {
  track_ids?: number[];
  video_ids?: number[];
  dataset_ids?: number[];
}

export interface RevisionRef {
  id: number;
  phase: number;
  author: string | null;
  parent_id: number | null;
  created_at: string;
  source: string | null;
}

export interface ReviewTrack {
  track_id: number;
  query: RefineQuery;
  status: string;
  accepted_revision_id: number | null;
  head: RevisionRef | null;
  points: WirePoint[] | null;
  task_phase: number | null;
  task_status: string | null;
  refiner: string | null;
  /** Phase-1 consensus: spread of the clicks (px) and number of answers per frame. */
  phase1_spread?: (number | null)[] | null;
  phase1_answers?: number[] | null;
}

export interface VideoReview {
  video: RefineVideo;
  challenging: boolean;
  tracks: ReviewTrack[];
}

export interface ReviewEvent {
  id: number;
  action: string;
  revision_id: number | null;
  reviewer: string | null;
  comment: string;
  created_at: string;
}

export interface TrackHistory {
  track_id: number;
  accepted_revision_id: number | null;
  head_revision_id: number | null;
  revisions: RevisionRef[];
  reviews: ReviewEvent[];
}

export interface RevisionPoints extends RevisionRef {
  points: WirePoint[];
}

export interface Comparison {
  a: number;
  b: number;
  moved_px: (number | null)[];
  flips: number[];
  frames_moved: number;
  mean_moved_px: number | null;
  max_moved_px: number | null;
  flips_to_hidden: number;
  flips_to_visible: number;
}

export interface ReviewBody {
  action: "accept" | "return";
  revision_id: number;
  comment?: string;
}

const enc = (v: number | string) => encodeURIComponent(String(v));

/** TanStack Query keys of the refinement admin pages. */
export const queueKeys = {
  all: ["refine", "queues"] as const,
  one: (id: number) => ["refine", "queues", id] as const,
};

export const refineApi = {
  home: () => request<RefinerHome>("/api/refine/home"),
  /** The refiner's current track in the queue, else the next; undefined (204) when none is left. */
  next: (queueId: number) =>
    request<RefineAssignment | undefined>(`/api/refine/queues/${enc(queueId)}/next`, { method: "POST" }),
  get: (leaseId: number) => request<RefineAssignment>(`/api/refine/assignments/${enc(leaseId)}`),
  heartbeat: (leaseId: number, viewed: [number, number][]) =>
    request<{ expires_at: string; viewed_frames: number }>(`/api/refine/assignments/${enc(leaseId)}/heartbeat`, {
      method: "POST",
      body: { viewed },
    }),
  save: (leaseId: number, body: RevisionSave) =>
    request<SavedRevision>(`/api/refine/assignments/${enc(leaseId)}/revisions`, { method: "POST", body }),
  /** Positions proposed for a span between two keyframes (403 assist_disabled unless the queue allows it). */
  assist: (leaseId: number, body: AssistBody) =>
    request<AssistAnswer>(`/api/refine/assignments/${enc(leaseId)}/assist`, { method: "POST", body }),
  submit: (leaseId: number, revisionId: number, viewed: [number, number][]) =>
    request<{ revision_id: number; phase3_queued: boolean }>(`/api/refine/assignments/${enc(leaseId)}/submit`, {
      method: "POST",
      body: { revision_id: revisionId, viewed },
    }),
  queues: () => request<RefineQueue[]>("/api/refine/queues"),
  queue: (queueId: number) => request<QueueDetail>(`/api/refine/queues/${enc(queueId)}`),
  createQueue: (body: QueueCreate) => request<RefineQueue>("/api/refine/queues", { method: "POST", body }),
  updateQueue: (queueId: number, body: { status?: "active" | "paused"; assist_enabled?: boolean; gold_share?: number }) =>
    request<RefineQueue>(`/api/refine/queues/${enc(queueId)}`, { method: "PATCH", body }),
  enqueue: (queueId: number, body: EnqueueBody) =>
    request<{ queued: number; skipped: Record<string, number> }>(`/api/refine/queues/${enc(queueId)}/tracks`, {
      method: "POST",
      body,
    }),
  setChallenging: (videoId: number, challenging: boolean) =>
    request<{ video_id: number; challenging: boolean; phase3_tasks: number }>(`/api/videos/${enc(videoId)}/challenging`, {
      method: "PUT",
      body: { challenging },
    }),
  videoReview: (videoId: number) => request<VideoReview>(`/api/videos/${enc(videoId)}/review`),
  history: (trackId: number) => request<TrackHistory>(`/api/tracks/${enc(trackId)}/history`),
  revision: (trackId: number, revisionId: number) =>
    request<RevisionPoints>(`/api/tracks/${enc(trackId)}/revisions/${enc(revisionId)}`),
  compare: (trackId: number, a: number, b: number) =>
    request<Comparison>(`/api/tracks/${enc(trackId)}/compare?a=${enc(a)}&b=${enc(b)}`),
  review: (trackId: number, body: ReviewBody) =>
    request<ReviewEvent>(`/api/tracks/${enc(trackId)}/review`, { method: "POST", body }),
};
