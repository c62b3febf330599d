import { keepPreviousData, useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { usersApi, type AccountFilter, type AccountPatch, type StaffCreate } from "./usersApi";

/** TanStack Query keys and hooks of the accounts page. */

export const userKeys = {
  all: ["users"] as const,
  list: (f: AccountFilter) => ["users", "list", f.roles.join(","), f.search ?? "", f.offset ?? 0, f.limit ?? 0] as const,
};

export function useAccounts(f: AccountFilter) {
  return useQuery({ queryKey: userKeys.list(f), queryFn: () => usersApi.list(f), placeholderData: keepPreviousData });
}

function useInvalidateAccounts() {
  const qc = useQueryClient();
  return () => qc.invalidateQueries({ queryKey: userKeys.all });
}

export function useCreateStaff() {
  const invalidate = useInvalidateAccounts();
  return useMutation({ mutationFn: (body: StaffCreate) => usersApi.createStaff(body), onSuccess: invalidate });
}

export function useCreateWorker() {
  const invalidate = useInvalidateAccounts();
  return useMutation({ mutationFn: (name: string) => usersApi.createWorker(name), onSuccess: invalidate });
}

export function useUpdateAccount() {
  const invalidate = useInvalidateAccounts();
  return useMutation({
    mutationFn: ({ id, patch }: { id: number; patch: AccountPatch }) => usersApi.update(id, patch),
    onSuccess: invalidate,
  });
}
