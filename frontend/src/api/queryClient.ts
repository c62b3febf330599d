import { MutationCache, QueryCache, QueryClient } from "@tanstack/react-query";
import { ApiError } from "./errors";

/** Per-query/mutation flags read by the one error policy below. */
export interface AppMeta extends Record<string, unknown> {
  /**
   * The request is itself an authentication attempt (login, worker link): its 401 means
   * "wrong credentials" and must be shown, not turned into a redirect.
   */
  authAttempt?: boolean;
}

declare module "@tanstack/react-query" {
  interface Register {
    defaultError: Error;
    queryMeta: AppMeta;
    mutationMeta: AppMeta;
  }
}

export function isUnauthorized(err: unknown): boolean {
  return err instanceof ApiError && err.status === 401;
}

/** Client errors will not improve on retry; network hiccups and 5xx may. */
export function shouldRetry(failureCount: number, err: unknown): boolean {
  if (err instanceof ApiError && err.status < 500) return false;
  return failureCount < 2;
}

/**
 * The app's single error policy: any 401 outside an explicit auth attempt means the session
 * is gone, so the cache is dropped and `onUnauthorized` sends the user to the login page.
 */
export function createQueryClient(onUnauthorized: () => void): QueryClient {
  const handle = (err: unknown, meta: AppMeta | undefined) => {
    if (isUnauthorized(err) && !meta?.authAttempt) onUnauthorized();
  };
  return new QueryClient({
    queryCache: new QueryCache({ onError: (err, query) => handle(err, query.meta) }),
    mutationCache: new MutationCache({
      onError: (err, _vars, _ctx, mutation) => handle(err, mutation.meta),
    }),
    defaultOptions: {
      queries: {
        retry: shouldRetry,
        staleTime: 30_000,
        refetchOnWindowFocus: false,
      },
      mutations: { retry: false },
    },
  });
}
