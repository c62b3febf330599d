import { request, upload, type UploadProgress } from "./client";

/** Wire types and calls of the admin's gold endpoints (backend api/gold.py, api/quality.py). */

export interface GoldVideo {
  video_id: number;
  name: string;
  dataset_id: number;
  dataset_name: string;
  /** kubric-npz, kubric-pickle, cotracker or synth. */
  source_format: string;
  source_name: string;
  width: number;
  height: number;
  num_frames: number;
  fps: number;
  tracks: number;
  created_at: string;
}

export interface GoldImportResult {
  dataset_id: number;
  dataset_name: string;
  videos: { id: number; name: string; width: number; height: number; num_frames: number; tracks: number }[];
  warnings: string[];
}

export interface VisCounts {
  visible: number;
  hidden: number;
}

/** Annotator accuracy (METRICS.md): shares in %, errors in px; null when nothing to count. */
export interface Accuracy {
  frames: number;
  gt_visible: number;
  both_visible: number;
  /** Threshold (px, as a string key) → % of ground-truth-visible frames within it. */
  within: Record<string, number | null>;
  within_of_visible: Record<string, number | null>;
  mean_error: number | null;
  median_error: number | null;
  p90_error: number | null;
  visibility_accuracy: number | null;
  false_hidden_rate: number | null;
  false_visible_rate: number | null;
  confusion: { gt_visible: VisCounts; gt_hidden: VisCounts };
}

export interface PhaseQuality {
  phase: number;
  name: string;
  tracks: number;
  accuracy: Accuracy;
  paper: { within_2: number; mean_error: number } | null;
  histogram: number[];
  error_by_offset: { offset: number; frames: number; mean_error: number; within_2_of_visible: number }[];
}

export interface QualityReport {
  scope: { kind: string; id: number; name: string };
  gold_tracks: number;
  thresholds: number[];
  /** Bin edges in px; the last (infinity) is null. */
  histogram_edges: (number | null)[];
  overall: Accuracy;
  phases: PhaseQuality[];
  paper_table: {
    phase: number;
    name: string;
    within_2: number | null;
    mean_error: number | null;
    paper_within_2: number;
    paper_mean_error: number;
  }[];
  tapvid_within_2: number;
  annotators: { user_id: number; name: string; phase: number; units: number; accuracy: Accuracy }[];
  videos: { video_id: number; name: string; phase: number; tracks: number; accuracy: Accuracy }[];
}

export type QualityScope = "campaigns" | "datasets";

export interface GoldImportRequest {
  file: File;
  dataset: string;
  name?: string;
  /** "WxH": fit the videos to the real videos' frame size. */
  size?: string;
  fps?: number;
}

const enc = (v: number | string) => encodeURIComponent(String(v));

export const goldApi = {
  videos: () => request<GoldVideo[]>("/api/gold/videos"),
  import: (body: GoldImportRequest, onProgress?: (p: UploadProgress) => void) => {
    const form = new FormData();
    form.append("file", body.file);
    form.append("dataset", body.dataset);
    if (body.name) form.append("name", body.name);
    if (body.size) form.append("size", body.size);
    if (body.fps !== undefined) form.append("fps", String(body.fps));
    return upload<GoldImportResult>("/api/gold/import", form, onProgress);
  },
  quality: (scope: QualityScope, id: number | string) => request<QualityReport>(`/api/quality/${scope}/${enc(id)}`),
};

export const qualityUrls = {
  plot: (scope: QualityScope, id: number | string, plot: "histogram" | "error_by_offset") =>
    `/api/quality/${scope}/${enc(id)}/plots/${plot}.svg`,
};
