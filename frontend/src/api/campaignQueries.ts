import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { campaignsApi, type Campaign, type CampaignCreate, type CampaignStatus } from "./campaignsApi";

/** TanStack Query keys and hooks of the admin campaign pages. */

type Id = number | string;

export const campaignKeys = {
  all: ["campaigns"] as const,
  one: (id: Id) => ["campaigns", String(id)] as const,
  progress: (id: Id) => ["campaigns", String(id), "progress"] as const,
};

export function useCampaigns() {
  return useQuery({ queryKey: campaignKeys.all, queryFn: campaignsApi.list });
}

export function useCampaign(id: Id) {
  return useQuery({ queryKey: campaignKeys.one(id), queryFn: () => campaignsApi.get(id) });
}

/** Progress refreshes on its own: leases come and go while the admin watches. */
export function useCampaignProgress(id: Id, refreshMs = 5_000) {
  return useQuery({
    queryKey: campaignKeys.progress(id),
    queryFn: () => campaignsApi.progress(id),
    refetchInterval: refreshMs,
    staleTime: 0,
  });
}

export function useCreateCampaign() {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (body: CampaignCreate) => campaignsApi.create(body),
    onSuccess: (created) => {
      qc.setQueryData(campaignKeys.one(created.id), created);
      return qc.invalidateQueries({ queryKey: campaignKeys.all, exact: true });
    },
  });
}

export function useSetCampaignStatus(id: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (status: CampaignStatus) => campaignsApi.setStatus(id, status),
    onSuccess: (c: Campaign) => {
      qc.setQueryData(campaignKeys.one(id), c);
      return qc.invalidateQueries({ queryKey: campaignKeys.all, exact: true });
    },
  });
}

export function useCreateCampaignWorker(id: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (displayName: string) => campaignsApi.createWorker(id, displayName),
    onSuccess: () => qc.invalidateQueries({ queryKey: campaignKeys.progress(id) }),
  });
}

export function useDeleteCampaign(id: Id) {
  const qc = useQueryClient();
  return useMutation({
    mutationFn: (force: boolean) => campaignsApi.remove(id, force),
    onSuccess: () => {
      qc.removeQueries({ queryKey: campaignKeys.one(id) });
      return qc.invalidateQueries({ queryKey: campaignKeys.all, exact: true });
    },
  });
}
