/**
 * Wire types of the backend API, in one file on purpose: the lead will generate
 * `schema.d.ts` from the backend's OpenAPI document, and then each alias below becomes
 * `components["schemas"]["..."]` without touching any caller.
 */

export type Role = "admin" | "refiner" | "worker";

export interface User {
  id: number | string;
  /** null for crowd workers, who enter through a signed link. */
  username: string | null;
  role: Role;
  display_name: string;
}

/** Answer of login, me and worker-link. */
export interface Session {
  user: User;
  csrf_token: string;
}

export interface LoginRequest {
  username: string;
  password: string;
}

export interface WorkerLinkRequest {
  token: string;
}

export interface Dataset {
  id: number | string;
  name: string;
  created_at: string;
  video_count: number;
}

export interface DatasetCreate {
  name: string;
}

export type SourceKind = "file" | "frames";

export interface Video {
  id: number | string;
  dataset_id: number | string;
  name: string;
  width: number;
  height: number;
  fps: number;
  num_frames: number;
  sha256: string;
  source_kind: SourceKind;
  created_at: string;
}

export interface UploadResult {
  video: Video;
  warnings: string[];
}

/** Every 4xx/5xx the backend renders itself has this body. */
export interface ApiErrorBody {
  error: string;
  detail: string;
}
