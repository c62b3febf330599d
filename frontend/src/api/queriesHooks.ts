import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import type { UploadProgress } from "./client";
import {
  queriesApi,
  type BoxSamplingParams,
  type MissingFrames,
  type NewQuery,
  type QueryPatch,
  type QueryPoint,
  type SamplingParams,
} from "./queriesApi";

/** Query keys and hooks for a video's masks and query points (see queries.ts). */

type Id = number | string;

export const queryPointKeys = {
  // Under ["videos", id] so that invalidating the video reaches them too.
  objects: (videoId: Id) => ["videos", String(videoId), "objects"] as const,
  queries: (videoId: Id) => ["videos", String(videoId), "queries"] as const,
};

export function useVideoObjects(videoId: Id, enabled = true) {
  return useQuery({ queryKey: queryPointKeys.objects(videoId), queryFn: () => queriesApi.objects(videoId), enabled });
}

export function useVideoQueries(videoId: Id, enabled = true) {
  return useQuery({ queryKey: queryPointKeys.queries(videoId), queryFn: () => queriesApi.list(videoId), enabled });
}

function useInvalidateVideo(videoId: Id) {
  const qc = useQueryClient();
  return () =>
    Promise.all([
      qc.invalidateQueries({ queryKey: queryPointKeys.objects(videoId) }),
      qc.invalidateQueries({ queryKey: queryPointKeys.queries(videoId) }),
    ]);
}

export function useImportMasks(videoId: Id, onProgress: (p: UploadProgress) => void) {
  const invalidate = useInvalidateVideo(videoId);
  return useMutation({
    mutationFn: ({ file, missingFrames }: { file: File; missingFrames?: MissingFrames }) =>
      queriesApi.importMasks(videoId, file, missingFrames, onProgress),
    // New masks can change objects, and the object (and bbox) under each query.
    onSuccess: invalidate,
  });
}

export function useSampleQueries(videoId: Id) {
  const invalidate = useInvalidateVideo(videoId);
  return useMutation({ mutationFn: (body: SamplingParams) => queriesApi.sample(videoId, body), onSuccess: invalidate });
}

export function useSampleBoxes(videoId: Id) {
  const invalidate = useInvalidateVideo(videoId);
  return useMutation({ mutationFn: (body: BoxSamplingParams) => queriesApi.sampleBoxes(videoId, body), onSuccess: invalidate });
}

export function useAddQuery(videoId: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (body: NewQuery) => queriesApi.add(videoId, body),
    onSuccess: (created) => {
      qc.setQueryData<QueryPoint[]>(queryPointKeys.queries(videoId), (list) => (list ? [...list, created] : [created]));
    },
  });
}

/**
 * Move or re-type a query. Optimistic: the marker stays where it was dropped while the PATCH
 * runs, and goes back if the server refuses (a labelled query answers 409).
 */
export function useEditQuery(videoId: Id) {
  const qc = useQueryClient();
  const key = queryPointKeys.queries(videoId);
  return useMutation({
    mutationFn: ({ id, patch }: { id: number; patch: QueryPatch }) => queriesApi.edit(id, patch),
    onMutate: async ({ id, patch }) => {
      await qc.cancelQueries({ queryKey: key });
      const before = qc.getQueryData<QueryPoint[]>(key);
      qc.setQueryData<QueryPoint[]>(key, (list) => list?.map((q) => (q.id === id ? { ...q, ...patch } : q)));
      return { before };
    },
    onError: (_err, _vars, context) => {
      if (context?.before) qc.setQueryData(key, context.before);
      // A refusal (e.g. labelled since the page loaded) means our list is stale: the fresh
      // one shows the query locked.
      return qc.invalidateQueries({ queryKey: key });
    },
    onSuccess: (updated) => {
      qc.setQueryData<QueryPoint[]>(key, (list) => list?.map((q) => (q.id === updated.id ? updated : q)));
    },
  });
}

export function useDeleteQuery(videoId: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (id: number) => queriesApi.remove(id),
    onError: () => qc.invalidateQueries({ queryKey: queryPointKeys.queries(videoId) }),
    onSuccess: (_none, id) => {
      qc.setQueryData<QueryPoint[]>(queryPointKeys.queries(videoId), (list) => list?.filter((q) => q.id !== id));
    },
  });
}
