import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import {
  datasetsApi,
  type ExportDownload,
  type ExportFormat,
  type ExportProgress,
  type RevisionPolicy,
  type Unconfirmed,
} from "./datasetsApi";
import { saveBlob } from "./download";
import { queryKeys } from "./queries";
import type { Dataset, Video } from "./types";

/** Query keys and hooks of the dataset page and the statistics page (see queries.ts). */

type Id = number | string;

export const datasetKeys = {
  // Under ["datasets", id] so that invalidating ["datasets"] (a new dataset, an upload) reaches them.
  dataset: (datasetId: Id) => ["datasets", String(datasetId), "info"] as const,
  stats: (datasetId: Id, revision: RevisionPolicy, unconfirmed: Unconfirmed = "keep") =>
    ["datasets", String(datasetId), "stats", revision, unconfirmed] as const,
};

export function useDataset(datasetId: Id) {
  return useQuery({ queryKey: datasetKeys.dataset(datasetId), queryFn: () => datasetsApi.get(datasetId) });
}

export function useDatasetStats(datasetId: Id, revision: RevisionPolicy, unconfirmed: Unconfirmed = "keep") {
  return useQuery({
    queryKey: datasetKeys.stats(datasetId, revision, unconfirmed),
    queryFn: ({ signal }) => datasetsApi.stats(datasetId, revision, signal, unconfirmed),
    // Statistics read every track and mask: recompute when asked (revisit, policy change), not on a timer.
    staleTime: 60_000,
  });
}

export interface ExportRequest {
  format: ExportFormat;
  revision: RevisionPolicy;
  /** Leave out the frames an assist proposed and nobody confirmed (default: keep them). */
  unconfirmed?: Unconfirmed;
  signal: AbortSignal;
}

export type ExportSaved = Omit<ExportDownload, "blob">;

/**
 * Download the export and hand it to the browser's downloads. A mutation, so that a 401
 * half-way goes through the app's one error policy (→ login). The result keeps no Blob: an
 * export can be gigabytes, and the saved copy is the browser's now.
 */
export function useExportDownload(
  datasetId: Id,
  onProgress: (p: ExportProgress) => void,
  save: (blob: Blob, filename: string) => void = saveBlob,
) {
  return useMutation({
    mutationFn: async ({ format, revision, unconfirmed, signal }: ExportRequest): Promise<ExportSaved> => {
      const { blob, ...saved } = await datasetsApi.export(datasetId, format, revision, {
        signal,
        onProgress,
        unconfirmed,
      });
      save(blob, saved.filename);
      return saved;
    },
  });
}

// ---- managing datasets and videos ------------------------------------------------------

export function useRenameDataset(datasetId: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (name: string) => datasetsApi.rename(datasetId, name),
    onSuccess: (d: Dataset) => {
      qc.setQueryData(datasetKeys.dataset(datasetId), d);
      return qc.invalidateQueries({ queryKey: queryKeys.datasets, exact: true });
    },
  });
}

export function useDeleteDataset(datasetId: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (force: boolean) => datasetsApi.remove(datasetId, force),
    onSuccess: () => {
      qc.removeQueries({ queryKey: ["datasets", String(datasetId)] });
      return qc.invalidateQueries({ queryKey: queryKeys.datasets, exact: true });
    },
  });
}

export function useRenameVideo(video: Pick<Video, "id" | "dataset_id">) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (name: string) => datasetsApi.renameVideo(video.id, name),
    onSuccess: (v: Video) => {
      qc.setQueryData(queryKeys.video(video.id), v);
      return qc.invalidateQueries({ queryKey: queryKeys.datasetVideos(video.dataset_id) });
    },
  });
}

export function useDeleteVideo(video: Pick<Video, "id" | "dataset_id">) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (force: boolean) => datasetsApi.removeVideo(video.id, force),
    onSuccess: () => {
      qc.removeQueries({ queryKey: queryKeys.video(video.id) });
      return Promise.all([
        qc.invalidateQueries({ queryKey: queryKeys.datasetVideos(video.dataset_id) }),
        qc.invalidateQueries({ queryKey: queryKeys.datasets, exact: true }),
        qc.invalidateQueries({ queryKey: ["campaigns"] }),
      ]);
    },
  });
}
