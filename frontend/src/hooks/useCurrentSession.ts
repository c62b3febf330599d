import { useOutletContext } from "react-router";
import type { Session } from "../api/types";

/** The session of a page rendered inside AppLayout (which only renders once it has one). */
export function useCurrentSession(): Session {
  return useOutletContext<Session>();
}
