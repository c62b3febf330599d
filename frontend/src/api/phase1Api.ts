import { request, setCsrfToken } from "./client";
import type { Session } from "./types";

/** Wire types and calls of the crowd worker's phase-1 endpoints (backend api/phase1.py). */

export interface CampaignRef {
  id: number;
  name: string;
  /** "active" or "paused". */
  status: string;
}

export interface EnterResult extends Session {
  campaign: CampaignRef;
}

export interface AssignmentVideo {
  id: number;
  width: number;
  height: number;
  num_frames: number;
  fps: number;
}

export interface AssignmentQuery {
  frame: number;
  x: number;
  y: number;
  /** [x0, y0, x1, y1] in video px, or null (no object mask). */
  bbox: number[] | null;
}

export interface ServerAnswer {
  frame: number;
  visible: boolean;
  x: number | null;
  y: number | null;
}

export interface Assignment {
  id: number;
  task_id: number;
  campaign: CampaignRef;
  video: AssignmentVideo;
  query: AssignmentQuery;
  /** The order to present; the query frame itself is not asked. */
  frames: number[];
  /** Latest answer per frame, for resuming. */
  answers: ServerAnswer[];
  expires_at: string;
  lease_seconds: number;
  submitted: boolean;
  segment_index: number;
  segment_count: number;
  completion_code: string | null;
  redirect_url: string | null;
}

export interface AnswerIn {
  idempotency_key: string;
  frame: number;
  visible: boolean;
  x?: number | null;
  y?: number | null;
  duration_ms?: number | null;
}

export interface SaveOut {
  saved: { idempotency_key: string; frame: number }[];
  lease_active: boolean;
}

export interface SubmitOut {
  completion_code: string;
  redirect_url: string | null;
  consolidated: boolean;
}

const enc = (v: number | string) => encodeURIComponent(String(v));

export const phase1Api = {
  /** A worker arrives through a campaign link with the crowd platform's ids. */
  enter: (token: string, params: Record<string, string>) =>
    request<EnterResult>(`/api/phase1/enter/${enc(token)}`, { method: "POST", body: { params } }).then((r) => {
      setCsrfToken(r.csrf_token);
      return r;
    }),
  resolveCampaign: (campaignToken: string) =>
    request<CampaignRef>(`/api/phase1/campaigns/resolve/${enc(campaignToken)}`),
  /** The worker's current segment, else a new one; undefined (204) when no work is left. */
  next: (campaignId: number | string) =>
    request<Assignment | undefined>(`/api/phase1/campaigns/${enc(campaignId)}/next`, { method: "POST" }),
  get: (assignmentId: number) => request<Assignment>(`/api/phase1/assignments/${enc(assignmentId)}`),
  heartbeat: (assignmentId: number) =>
    request<{ expires_at: string }>(`/api/phase1/assignments/${enc(assignmentId)}/heartbeat`, { method: "POST" }),
  saveAnswers: (assignmentId: number, answers: AnswerIn[]) =>
    request<SaveOut>(`/api/phase1/assignments/${enc(assignmentId)}/answers`, { method: "POST", body: { answers } }),
  submit: (assignmentId: number) =>
    request<SubmitOut>(`/api/phase1/assignments/${enc(assignmentId)}/submit`, { method: "POST" }),
};
