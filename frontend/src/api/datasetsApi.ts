import { request } from "./client";
import { downloadFile, intHeader, type DownloadProgress } from "./download";
import type { Dataset, Video } from "./types";

/**
 * Dataset page, export downloads and dataset statistics. The wire types mirror
 * backend/tracklabel/export/schemas.py (DatasetStatsOut); like types.ts they become aliases of
 * the generated schema once it exists.
 */

export type ExportFormat = "itto" | "tapvid" | "csv";
export type RevisionPolicy = "accepted" | "newest" | "phase1" | "phase2" | "phase3";
/** Frames an assist proposed and nobody confirmed: exported like the rest, or left out. */
export type Unconfirmed = "keep" | "omit";

/** Frames per provenance (backend/tracklabel/tracks/provenance.py). */
export interface ProvenanceFrames {
  human: number;
  confirmed: number;
  unconfirmed: number;
}

export interface Displacement {
  /** % of the native frame diagonal. */
  normalised_mean: number;
  normalised_std: number;
  pixels_mean: number;
  pixels_std: number;
}

export interface Bor {
  videos: number;
  /** Fractions 0–1 (the paper's Table 2 prints them with two decimals). */
  video_mean: number;
  video_std: number;
  object_mean: number;
  object_std: number;
}

/** tracklabel.metrics.stats.DatasetStats; percentages are 0–100. */
export interface Stats {
  num_videos: number;
  num_tracks: number;
  total_frames: number;
  mean_track_duration: number | null;
  static_share: number | null;
  reappearance_mean: number | null;
  occlusion_rate_mean: number | null;
  objects_per_video: number | null;
  objects_source: string | null;
  motion_buckets: Record<string, number | null>;
  frame_to_start: Displacement | null;
  frame_to_frame: Displacement | null;
  bor: Bor | null;
  tracks_per_kind: Record<string, number>;
  errors: string[];
}

export interface VideoStats {
  video_id: number;
  name: string;
  num_frames: number;
  width: number;
  height: number;
  has_masks: boolean;
  skipped_tracks: number;
  stats: Stats;
  provenance_frames: ProvenanceFrames;
}

export interface DatasetStats {
  dataset: { id: number; name: string };
  revision_policy: RevisionPolicy;
  unconfirmed: Unconfirmed;
  skipped_tracks: number;
  /** The keys of motion_buckets, in bucket order. */
  motion_bucket_labels: string[];
  /** One sentence per figure (num_tracks, static_share, motion_buckets, bor, …). */
  definitions: Record<string, string>;
  overall: Stats;
  provenance_frames: ProvenanceFrames;
  videos: VideoStats[];
}

export interface ExportCounts {
  /** X-Tracklabel-Tracks / X-Tracklabel-Skipped-Tracks (null if a proxy dropped them). */
  tracks: number | null;
  skipped: number | null;
}

export interface ExportProgress extends DownloadProgress, ExportCounts {
  filename: string;
}

export interface ExportDownload extends ExportCounts {
  blob: Blob;
  filename: string;
  bytes: number;
}

function countsOf(headers: Headers): ExportCounts {
  return {
    tracks: intHeader(headers, "X-Tracklabel-Tracks"),
    skipped: intHeader(headers, "X-Tracklabel-Skipped-Tracks"),
  };
}

type Id = number | string;
const enc = (id: Id) => encodeURIComponent(String(id));

export function exportUrl(
  datasetId: Id,
  format: ExportFormat,
  revision: RevisionPolicy,
  unconfirmed: Unconfirmed = "keep",
): string {
  const q = new URLSearchParams({ format, revision });
  if (unconfirmed !== "keep") q.set("unconfirmed", unconfirmed);
  return `/api/datasets/${enc(datasetId)}/export?${q.toString()}`;
}

const forceQuery = (force: boolean) => (force ? "?force=true" : "");

export const datasetsApi = {
  get: (datasetId: Id) => request<Dataset>(`/api/datasets/${enc(datasetId)}`),
  rename: (datasetId: Id, name: string) =>
    request<Dataset>(`/api/datasets/${enc(datasetId)}`, { method: "PATCH", body: { name } }),
  /** Refused (409 active_leases) while people work on its tracks, unless `force`. */
  remove: (datasetId: Id, force = false) =>
    request<undefined>(`/api/datasets/${enc(datasetId)}${forceQuery(force)}`, { method: "DELETE" }),
  renameVideo: (videoId: Id, name: string) =>
    request<Video>(`/api/videos/${enc(videoId)}`, { method: "PATCH", body: { name } }),
  removeVideo: (videoId: Id, force = false) =>
    request<undefined>(`/api/videos/${enc(videoId)}${forceQuery(force)}`, { method: "DELETE" }),
  stats: (datasetId: Id, revision: RevisionPolicy, signal?: AbortSignal, unconfirmed: Unconfirmed = "keep") => {
    const q = new URLSearchParams({ revision });
    if (unconfirmed !== "keep") q.set("unconfirmed", unconfirmed);
    return request<DatasetStats>(`/api/datasets/${enc(datasetId)}/stats?${q.toString()}`, { signal });
  },
  /** The streamed export as one Blob; progress carries the counts from the headers. */
  async export(
    datasetId: Id,
    format: ExportFormat,
    revision: RevisionPolicy,
    options: { signal?: AbortSignal; onProgress?: (p: ExportProgress) => void; unconfirmed?: Unconfirmed } = {},
  ): Promise<ExportDownload> {
    const fallbackName = `dataset-${String(datasetId)}_${format}${format === "tapvid" ? ".pkl" : ".zip"}`;
    let started: ExportCounts & { filename: string } = { tracks: null, skipped: null, filename: fallbackName };
    const result = await downloadFile(exportUrl(datasetId, format, revision, options.unconfirmed), {
      signal: options.signal,
      fallbackName,
      onStart: (headers, filename) => {
        started = { ...countsOf(headers), filename };
      },
      onProgress: (p) => options.onProgress?.({ ...p, ...started }),
    });
    return { blob: result.blob, filename: result.filename, bytes: result.bytes, ...countsOf(result.headers) };
  },
} as const;
