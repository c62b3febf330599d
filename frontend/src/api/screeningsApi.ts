import { request } from "./client";

/** Wire types and calls of the admin's screening endpoints (backend api/screenings.py). */

export type ScreeningStatus = "candidate" | "promoted" | "rejected";

export interface Screening {
  id: number;
  candidate: { id: number; username: string | null; display_name: string; screening_status: ScreeningStatus };
  queue_id: number;
  queue_name: string;
  gold_video_ids: number[];
  /** Share (0–1) of visible gold points within 2 px needed to pass. */
  threshold: number;
  /** Where the candidate signs in and finds the screening on their refinement home. */
  link: string;
  tracks: number;
  submitted: number;
  complete: boolean;
  frames: number;
  /** % of visible ground-truth points within 2 px. */
  within_2: number | null;
  mean_error: number | null;
  visibility_accuracy: number | null;
  /** Against the threshold once every track is submitted; null before. */
  passed: boolean | null;
  decision: "promoted" | "rejected" | null;
  decided_at: string | null;
  created_at: string;
}

export interface ScreeningCreate {
  candidate_id: number;
  gold_video_ids: number[];
  threshold?: number;
}

export type ScreeningAction = "promote" | "reject";

const enc = (v: number) => encodeURIComponent(String(v));

export const screeningsApi = {
  list: () => request<Screening[]>("/api/screenings"),
  create: (body: ScreeningCreate) => request<Screening>("/api/screenings", { method: "POST", body }),
  decide: (id: number, action: ScreeningAction) =>
    request<Screening>(`/api/screenings/${enc(id)}/decision`, { method: "POST", body: { action } }),
};
