import { request } from "./client";

/** Wire types and calls of the admin campaign endpoints (backend api/campaigns.py). */

export type CampaignStatus = "active" | "paused" | "closed";

export interface Campaign {
  id: number;
  name: string;
  segment_length: number;
  redundancy: number;
  lease_seconds: number;
  gold_share: number;
  completion_code: string;
  redirect_url: string | null;
  /** Entry needs MTurk's assignmentId and hitId, or Prolific's SESSION_ID and STUDY_ID. */
  require_platform_ids: boolean;
  /** A new lease lasts this long (at most lease_seconds) until its first saved answer. */
  first_answer_seconds: number;
  /** Faster than this per frame (median) is flagged in the payment sheet; 0 = no check. */
  min_seconds_per_frame: number;
  /** "active", "paused" or "closed". */
  status: string;
  created_at: string;
  /** The campaign link to give to a crowd platform: http://host/c/<token>. */
  link: string;
  video_ids: number[];
  /** The imported gold videos mixed in (each campaign labels its own copies). */
  gold_video_ids: number[];
}

export interface CampaignCreated extends Campaign {
  tasks: number;
  tracks: number;
  skipped_tracks: number;
  gold_tasks: number;
  /** What could still let a worker tell the gold videos apart (size, fps, length). */
  warnings: string[];
}

export interface CampaignCreate {
  name: string;
  video_ids: number[];
  /** Frames per segment; 0 = the whole track in one segment. */
  segment_length: number;
  /** k: workers per segment. */
  redundancy: number;
  lease_seconds: number;
  gold_share: number;
  gold_video_ids?: number[];
  completion_code?: string;
  redirect_url?: string;
  require_platform_ids?: boolean;
  first_answer_seconds?: number;
  min_seconds_per_frame?: number;
}

export interface VideoProgress {
  video_id: number;
  name: string;
  tracks: number;
  tracks_done: number;
  segments: number;
  slots: number;
  slots_submitted: number;
  active_leases: number;
  /** A campaign copy of a gold video. */
  gold: boolean;
}

export interface WorkerProgress {
  user_id: number;
  display_name: string;
  platform: string | null;
  external_id: string | null;
  answers: number;
  segments_submitted: number;
  active_leases: number;
  seconds_working: number;
  median_seconds_per_answer: number | null;
  /** Accuracy on this campaign's gold segments: frames counted, % within 2 px, mean error (px). */
  gold_frames: number;
  gold_within_2: number | null;
  gold_mean_error: number | null;
  gold_visibility_accuracy: number | null;
}

export interface CampaignProgress {
  campaign_id: number;
  videos: VideoProgress[];
  workers: WorkerProgress[];
}

export interface CampaignWorker {
  id: number;
  display_name: string;
  /** Personal link: http://host/w/<token>?campaign=<campaign token>. */
  link: string;
}

const enc = (v: number | string) => encodeURIComponent(String(v));

export const campaignsApi = {
  list: () => request<Campaign[]>("/api/campaigns"),
  get: (id: number | string) => request<Campaign>(`/api/campaigns/${enc(id)}`),
  create: (body: CampaignCreate) => request<CampaignCreated>("/api/campaigns", { method: "POST", body }),
  setStatus: (id: number | string, status: CampaignStatus) =>
    request<Campaign>(`/api/campaigns/${enc(id)}`, { method: "PATCH", body: { status } }),
  /** Refused (409 active_leases) while workers hold a segment, unless `force`. */
  remove: (id: number | string, force = false) =>
    request<undefined>(`/api/campaigns/${enc(id)}${force ? "?force=true" : ""}`, { method: "DELETE" }),
  progress: (id: number | string) => request<CampaignProgress>(`/api/campaigns/${enc(id)}/progress`),
  createWorker: (id: number | string, displayName: string) =>
    request<CampaignWorker>(`/api/campaigns/${enc(id)}/workers`, {
      method: "POST",
      body: { display_name: displayName },
    }),
};

export type PaymentPlatform = "mturk" | "prolific";

export const campaignUrls = {
  workersCsv: (id: number | string) => `/api/campaigns/${enc(id)}/workers.csv`,
  /** One row per platform assignment (phase1/payments.py); `platform`: only its rows. */
  paymentsCsv: (id: number | string, platform?: PaymentPlatform) =>
    `/api/campaigns/${enc(id)}/payments.csv${platform ? `?platform=${platform}` : ""}`,
};
