import { getCsrfToken } from "../api/client";
import { api } from "../api/endpoints";

/**
 * A page that started offline has no CSRF token: fetch the session before the first unsafe
 * request once the network is back.
 */
export async function ensureSession(): Promise<void> {
  if (getCsrfToken() === null) await api.auth.me();
}
