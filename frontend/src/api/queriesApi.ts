import { request, upload, type UploadProgress } from "./client";
import { ApiError } from "./errors";

/**
 * Object masks and query points of a video (backend/tracklabel/api/queries.py). Like types.ts,
 * these wire types become aliases of the generated OpenAPI schema once it exists.
 */

type Id = number | string;
const enc = (id: Id) => encodeURIComponent(String(id));

export type QueryKind = "gradient" | "random" | "background" | "manual";
export type QueryOrigin = "algorithmic" | "manual" | "imported";
export const QUERY_KINDS: readonly QueryKind[] = ["gradient", "random", "background", "manual"];

/** ObjectOut: one object of the video's masks (label = pixel value in the masks). */
export interface VideoObject {
  id: number;
  label: number;
  name: string;
  is_moving: boolean;
  max_centroid_shift: number;
  first_frame: number | null;
  last_frame: number | null;
  frames_present: number;
  /** "#rrggbb", the colour of the object in the mask overlay. */
  color: string;
}

export interface MaskImportResult {
  objects: VideoObject[];
  frames_with_masks: number;
  /** Frames the import had no file for that kept their current masks (missing_frames=keep). */
  frames_kept: number;
  /** Frames with objects that the import emptied (missing_frames=clear). */
  frames_cleared: number;
}

/**
 * What a re-import does with frames that have objects now but no file in the zip. Without a
 * choice the server refuses such an import (409 `masks_not_covering`, naming the frames).
 */
export type MissingFrames = "keep" | "clear";
export const MASKS_NOT_COVERING = "masks_not_covering";

/** The server refused a re-import that has no file for frames with objects now. */
export function isNotCovering(error: unknown): error is ApiError {
  return error instanceof ApiError && error.code === MASKS_NOT_COVERING;
}

/** QueryOut. x, y in video px (pixel (i, j) has its centre at (j + 0.5, i + 0.5)). */
export interface QueryPoint {
  id: number;
  video_id: number;
  track_id: number;
  kind: QueryKind;
  origin: QueryOrigin;
  object_id: number | null;
  object_label: number | null;
  frame: number;
  x: number;
  y: number;
  /** The object's box at the query frame, [x0, y0, x1, y1) in video px. */
  bbox: [number, number, number, number] | null;
  /** Has a task or a revision: moving, re-typing and deleting are refused (409). */
  labelled: boolean;
}

/** SamplingIn; every field optional, the server's defaults are the paper's. */
export interface SamplingParams {
  seed?: number;
  every_k?: number | null;
  fractions?: number[];
  points_per_area?: number;
  cap?: number | null;
  sobel_threshold?: number;
  interior_margin?: number;
  background_max_share?: number;
  background_points?: number | null;
}

export type BoxCoords = [number, number, number, number];

/** The boxes drawn on one query frame (objects move: each frame has its own). */
export interface FrameBoxesIn {
  frame: number;
  foreground?: BoxCoords[];
  background?: BoxCoords[];
}

export interface BoxSamplingParams {
  n: number;
  foreground_share?: number;
  seed?: number;
  query_frames?: number[];
  frame_boxes?: FrameBoxesIn[];
}

/** Report entries use the object's label (its value in the masks), not its database id. */
export interface ObjectCount {
  object_id: number;
  frame: number;
  area: number;
  p: number;
  gradient: number;
  random: number;
}

export interface SkippedObject {
  object_id: number;
  frame: number;
  reason: "absent" | "no_interior";
}

export interface Shortfall {
  object_id: number | null;
  frame: number;
  kind: "gradient" | "random" | "background";
  wanted: number;
  got: number;
}

export interface SamplingReport {
  query_frames: number[];
  counts: ObjectCount[];
  skipped: SkippedObject[];
  shortfalls: Shortfall[];
  background_allowed: number;
  background_target: number;
}

export interface SamplingResult {
  run_id: number;
  created: number;
  removed: number;
  kept_labelled: number;
  skipped_duplicates: number;
  report: SamplingReport;
}

export interface NewQuery {
  frame: number;
  x: number;
  y: number;
  kind?: QueryKind;
}

export interface QueryPatch {
  x?: number;
  y?: number;
  kind?: QueryKind;
}

export const queriesApi = {
  objects: (videoId: Id) => request<VideoObject[]>(`/api/videos/${enc(videoId)}/objects`),
  list: (videoId: Id) => request<QueryPoint[]>(`/api/videos/${enc(videoId)}/queries`),
  importMasks: (
    videoId: Id,
    file: File,
    missingFrames?: MissingFrames,
    onProgress?: (p: UploadProgress) => void,
    signal?: AbortSignal,
  ) => {
    const form = new FormData();
    form.append("file", file, file.name);
    const query = missingFrames ? `?missing_frames=${missingFrames}` : "";
    return upload<MaskImportResult>(`/api/videos/${enc(videoId)}/masks${query}`, form, onProgress, signal);
  },
  sample: (videoId: Id, body: SamplingParams) =>
    request<SamplingResult>(`/api/videos/${enc(videoId)}/sampling`, { method: "POST", body }),
  sampleBoxes: (videoId: Id, body: BoxSamplingParams) =>
    request<SamplingResult>(`/api/videos/${enc(videoId)}/sampling/boxes`, { method: "POST", body }),
  add: (videoId: Id, body: NewQuery) =>
    request<QueryPoint>(`/api/videos/${enc(videoId)}/queries`, { method: "POST", body }),
  edit: (queryId: Id, body: QueryPatch) => request<QueryPoint>(`/api/queries/${enc(queryId)}`, { method: "PATCH", body }),
  remove: (queryId: Id) => request<undefined>(`/api/queries/${enc(queryId)}`, { method: "DELETE" }),
} as const;

/**
 * The mask overlay of frame t (RGBA PNG). `version` changes after a re-import, so that no
 * decoded overlay of the old masks is reused.
 */
export function maskOverlayUrl(videoId: Id, t: number, version = 0): string {
  return `/api/videos/${enc(videoId)}/masks/${String(t)}${version ? `?v=${String(version)}` : ""}`;
}
