import { useQueryClient } from "@tanstack/react-query";
import { useEffect, useState } from "react";
import { Link, useParams } from "react-router";
import { api } from "../../api/endpoints";
import { refineApi } from "../../api/refineApi";
import { queryKeys } from "../../api/queries";
import type { Session } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Header } from "../../components/Header";
import { Spinner } from "../../components/Spinner";
import { loginPathFor } from "../../router";
import { bootPlayer, type PlayerBoot } from "../../refine/boot";
import { DraftStore } from "../../refine/draft";
import { browserStorage } from "../../refine/useRefineSession";
import { RefineWorkbench } from "./RefineWorkbench";

const SERVICE_WORKER = "/phase1-sw.js";

/** `/refine/a/:leaseId` — the refiner's player for one track (works offline once opened). */
export function PlayerPage() {
  const { leaseId = "" } = useParams();
  const id = Number(leaseId);
  const [booted, setBooted] = useState<{ id: number; boot: PlayerBoot } | null>(null);
  const boot = booted?.id === id ? booted.boot : null;
  const qc = useQueryClient();
  useEffect(() => {
    if ("serviceWorker" in navigator && window.isSecureContext) {
      navigator.serviceWorker.register(SERVICE_WORKER, { scope: "/refine/" }).catch(() => undefined);
    }
  }, []);
  useEffect(() => {
    let live = true;
    const local = browserStorage("local");
    void api.auth
      .me()
      .then((s) => qc.setQueryData(queryKeys.me, s))
      .catch(() => undefined)
      .then(() =>
        bootPlayer(id, { get: refineApi.get, local, session: browserStorage("session"), store: new DraftStore(local) }),
      )
      .then((b) => {
        if (live) setBooted({ id, boot: b });
      });
    return () => {
      live = false;
    };
  }, [id, qc]);
  const user = qc.getQueryData<Session>(queryKeys.me)?.user ?? null;
  return (
    <div className="app refine-app">
      <Header user={user} />
      <main className="refine-page">
        {boot === null && <Spinner label="Opening the track" />}
        {boot?.kind === "signed-out" && (
          <div className="notice notice-error">
            Your session has ended. <Link to={loginPathFor(`/refine/a/${leaseId}`)}>Log in again</Link>; edits you made are kept in this browser.
          </div>
        )}
        {boot?.kind === "offline" && <div className="notice notice-error">No network, and this track was never opened in this browser.</div>}
        {boot?.kind === "error" && <ErrorNotice error={boot.error} />}
        {boot?.kind === "ready" && (
          <RefineWorkbench key={boot.assignment.id} assignment={boot.assignment} draft={boot.draft} offline={boot.offline} restored={boot.restored} />
        )}
      </main>
    </div>
  );
}
