import { request } from "./client";
import type { Role } from "./types";

/** Wire types and calls of the admin account endpoints (backend api/users.py). */

export interface Account {
  id: number;
  username: string | null;
  display_name: string;
  role: Role;
  is_active: boolean;
  platform: string | null;
  external_id: string | null;
  created_at: string;
  /** A crowd worker's personal signed link; null for staff. */
  link: string | null;
}

export interface AccountPage {
  items: Account[];
  total: number;
}

export type StaffRole = "admin" | "refiner";

export interface StaffCreate {
  username: string;
  password: string;
  role: StaffRole;
  display_name?: string;
}

export interface AccountPatch {
  is_active?: boolean;
  display_name?: string;
}

export interface AccountFilter {
  roles: readonly Role[];
  search?: string;
  offset?: number;
  limit?: number;
}

export function accountListPath(f: AccountFilter): string {
  const q = new URLSearchParams();
  for (const r of f.roles) q.append("role", r);
  if (f.search?.trim()) q.set("search", f.search.trim());
  if (f.offset) q.set("offset", String(f.offset));
  if (f.limit) q.set("limit", String(f.limit));
  const s = q.toString();
  return s ? `/api/users?${s}` : "/api/users";
}

export const usersApi = {
  list: (f: AccountFilter) => request<AccountPage>(accountListPath(f)),
  createStaff: (body: StaffCreate) => request<Account>("/api/users", { method: "POST", body }),
  update: (id: number, patch: AccountPatch) =>
    request<Account>(`/api/users/${encodeURIComponent(String(id))}`, { method: "PATCH", body: patch }),
  /** A crowd worker with a personal link (backend api/workers.py). */
  createWorker: (displayName: string) =>
    request<{ id: number; display_name: string; link: string }>("/api/workers", {
      method: "POST",
      body: { display_name: displayName },
    }),
} as const;
