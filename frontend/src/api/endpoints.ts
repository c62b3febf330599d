import { request, setCsrfToken, upload, type UploadProgress } from "./client";
import type {
  Dataset,
  DatasetCreate,
  LoginRequest,
  Session,
  UploadResult,
  Video,
  WorkerLinkRequest,
} from "./types";

/** Typed endpoint functions: one per backend route, no React in here. */

type Id = number | string;
const enc = (id: Id) => encodeURIComponent(String(id));

function remember(session: Session): Session {
  setCsrfToken(session.csrf_token);
  return session;
}

export const api = {
  auth: {
    login: (body: LoginRequest) =>
      request<Session>("/api/auth/login", { method: "POST", body }).then(remember),
    me: () => request<Session>("/api/auth/me").then(remember),
    logout: () =>
      request<undefined>("/api/auth/logout", { method: "POST" }).finally(() => {
        setCsrfToken(null);
      }),
    workerLink: (body: WorkerLinkRequest) =>
      request<Session>("/api/auth/worker-link", { method: "POST", body }).then(remember),
  },
  datasets: {
    list: () => request<Dataset[]>("/api/datasets"),
    create: (body: DatasetCreate) => request<Dataset>("/api/datasets", { method: "POST", body }),
    videos: (datasetId: Id) => request<Video[]>(`/api/datasets/${enc(datasetId)}/videos`),
    uploadVideo: (
      datasetId: Id,
      file: File,
      options: { name?: string; onProgress?: (p: UploadProgress) => void; signal?: AbortSignal } = {},
    ) => {
      const form = new FormData();
      form.append("file", file, file.name);
      if (options.name) form.append("name", options.name);
      return upload<UploadResult>(
        `/api/datasets/${enc(datasetId)}/videos`,
        form,
        options.onProgress,
        options.signal,
      );
    },
  },
  videos: {
    get: (videoId: Id) => request<Video>(`/api/videos/${enc(videoId)}`),
  },
} as const;

/** URLs the browser loads directly (img src, FrameCache). */
export const mediaUrls = {
  frame: (videoId: Id, t: number) => `/api/videos/${enc(videoId)}/frames/${t}`,
  thumbnail: (videoId: Id) => `/api/videos/${enc(videoId)}/thumbnail`,
};
