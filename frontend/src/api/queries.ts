import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useNavigate } from "react-router";
import type { UploadProgress } from "./client";
import { api } from "./endpoints";
import type { Session } from "./types";

/** Query keys and hooks: the only way components reach server state. */

type Id = number | string;

export const queryKeys = {
  me: ["auth", "me"] as const,
  datasets: ["datasets"] as const,
  datasetVideos: (datasetId: Id) => ["datasets", String(datasetId), "videos"] as const,
  video: (videoId: Id) => ["videos", String(videoId)] as const,
};

export function useSession() {
  return useQuery({ queryKey: queryKeys.me, queryFn: api.auth.me, staleTime: 5 * 60_000 });
}

export function useLogin() {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: api.auth.login,
    meta: { authAttempt: true },
    onSuccess: (session: Session) => {
      qc.clear();
      qc.setQueryData(queryKeys.me, session);
    },
  });
}

export function useWorkerLink() {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (token: string) => api.auth.workerLink({ token }),
    meta: { authAttempt: true },
    onSuccess: (session: Session) => {
      qc.clear();
      qc.setQueryData(queryKeys.me, session);
    },
  });
}

export function useLogout() {
  const qc = useQueryClient();
  const navigate = useNavigate();
  return useMutation({
    mutationFn: api.auth.logout,
    // Logging out with an already-expired session is still a successful log-out.
    meta: { authAttempt: true },
    onSettled: async () => {
      // Leave the signed-in pages first: clearing the cache under them would refetch the
      // session, 401, and bounce to /login?next=<this page>.
      await navigate("/login", { replace: true });
      qc.clear();
    },
  });
}

export function useDatasets() {
  return useQuery({ queryKey: queryKeys.datasets, queryFn: api.datasets.list });
}

export function useDatasetVideos(datasetId: Id) {
  return useQuery({
    queryKey: queryKeys.datasetVideos(datasetId),
    queryFn: () => api.datasets.videos(datasetId),
  });
}

export function useCreateDataset() {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: api.datasets.create,
    onSuccess: () => qc.invalidateQueries({ queryKey: queryKeys.datasets }),
  });
}

export function useUploadVideo(datasetId: Id, onProgress: (p: UploadProgress) => void) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: ({ file, name }: { file: File; name?: string }) =>
      api.datasets.uploadVideo(datasetId, file, { name, onProgress }),
    onSuccess: () =>
      Promise.all([
        qc.invalidateQueries({ queryKey: queryKeys.datasetVideos(datasetId) }),
        qc.invalidateQueries({ queryKey: queryKeys.datasets, exact: true }),
      ]),
  });
}

export function useVideo(videoId: Id) {
  return useQuery({ queryKey: queryKeys.video(videoId), queryFn: () => api.videos.get(videoId) });
}
