import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import type { UploadProgress } from "./client";
import { goldApi, type GoldImportRequest, type QualityScope } from "./goldApi";
import { queryKeys } from "./queries";

/** TanStack Query keys and hooks of the gold pages. */

export const goldKeys = {
  videos: ["gold", "videos"] as const,
  quality: (scope: QualityScope, id: number | string) => ["gold", "quality", scope, String(id)] as const,
};

export function useGoldVideos() {
  return useQuery({ queryKey: goldKeys.videos, queryFn: goldApi.videos });
}

export function useImportGold(onProgress: (p: UploadProgress) => void) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (body: GoldImportRequest) => goldApi.import(body, onProgress),
    onSuccess: () =>
      Promise.all([
        qc.invalidateQueries({ queryKey: goldKeys.videos }),
        qc.invalidateQueries({ queryKey: queryKeys.datasets }),
      ]),
  });
}

/** Scores change while workers label: refreshed on a timer like the campaign progress. */
export function useQuality(scope: QualityScope, id: number | string, refreshMs = 10_000) {
  return useQuery({
    queryKey: goldKeys.quality(scope, id),
    queryFn: () => goldApi.quality(scope, id),
    refetchInterval: refreshMs,
  });
}
