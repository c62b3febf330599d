import { useQueryClient } from "@tanstack/react-query";
import { useCallback, useEffect, useRef, useState } from "react";
import { useLocation, useParams, useSearchParams } from "react-router";
import { api } from "../../api/endpoints";
import { phase1Api, type SubmitOut } from "../../api/phase1Api";
import { queryKeys } from "../../api/queries";
import type { Session, User } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Header } from "../../components/Header";
import { Spinner } from "../../components/Spinner";
import { bootWork, type BootState } from "../../phase1/boot";
import { pointKey, whichPoint, type LocalAnswer } from "../../phase1/labelling";
import { loadLast, rememberWorkPage, saveLast } from "../../phase1/memory";
import { platformParams } from "../../phase1/platform";
import { CompletionScreen } from "./CompletionScreen";
import { LabelTask } from "./LabelTask";

const SERVICE_WORKER = "/phase1-sw.js";

/** Lets a worker reload this page while offline (public/phase1-sw.js caches the app shell). */
function useOfflineShell(): void {
  useEffect(() => {
    if (!("serviceWorker" in navigator) || !window.isSecureContext) return;
    navigator.serviceWorker.register(SERVICE_WORKER, { scope: "/work/" }).catch(() => undefined);
  }, []);
}

const deps = {
  me: api.auth.me,
  get: phase1Api.get,
  next: phase1Api.next,
  loadLast,
  saveLast,
};

/** `/work/:campaignId` — the crowd worker's labelling page for one campaign. */
export function WorkPage() {
  const { campaignId = "" } = useParams();
  const [search] = useSearchParams();
  const [params] = useState(() => platformParams(search));
  const platformAssignment = params.assignmentId ?? null;
  const [state, setState] = useState<BootState | null>(null);
  // Tasks this worker started on this page, and which point each was: a task on a point other
  // than the last one is announced as a new point.
  const [seen, setSeen] = useState<{ id: number; point: string }[]>([]);
  const task = state?.kind === "task" ? state.assignment : null;
  const which = task ? whichPoint(seen, task.id) : ({ task: 1, change: "first" } as const);
  const qc = useQueryClient();
  useOfflineShell();
  // The logo (and the home page) lead back here, with the platform's parameters.
  const location = useLocation();
  const here = `${location.pathname}${location.search}`;
  useEffect(() => {
    rememberWorkPage(here);
  }, [here]);

  // Each boot has a serial number: an answer from an older one (a retry raced it) is dropped.
  const serial = useRef(0);
  const run = useCallback(
    (another: boolean) => {
      const n = ++serial.current;
      void bootWork(campaignId, platformAssignment, deps, { another }).then((s) => {
        if (serial.current !== n) return;
        setState(s);
        if (s.kind === "task") {
          const a = s.assignment;
          setSeen((list) => (list.some((x) => x.id === a.id) ? list : [...list, { id: a.id, point: pointKey(a) }]));
        }
      });
    },
    [campaignId, platformAssignment],
  );
  const start = (another = false) => {
    setState(null);
    run(another);
  };

  useEffect(() => {
    run(false);
  }, [run]);

  const onSubmitted = useCallback(
    (result: SubmitOut) => {
      const last = loadLast(campaignId);
      if (last) {
        saveLast(campaignId, {
          ...last,
          assignment: { ...last.assignment, submitted: true },
          completion: { code: result.completion_code, redirectUrl: result.redirect_url },
        });
      }
      setState((s) => ({
        kind: "done",
        code: result.completion_code,
        redirectUrl: result.redirect_url,
        user: s && "user" in s ? s.user : null,
        platformPosted: false,
      }));
    },
    [campaignId],
  );

  const onPlatformPosted = useCallback(() => {
    const last = loadLast(campaignId);
    if (last) saveLast(campaignId, { ...last, mturkPosted: true });
  }, [campaignId]);

  const onAnswersChange = useCallback(
    (answers: ReadonlyMap<number, LocalAnswer>) => {
      const last = loadLast(campaignId);
      if (!last || last.completion) return;
      saveLast(campaignId, {
        ...last,
        assignment: { ...last.assignment, answers: [...answers].map(([frame, a]) => ({ frame, ...a })) },
      });
    },
    [campaignId],
  );

  const who = state && "user" in state ? state.user : null;
  const headerUser: User | null = who
    ? { id: who.id, display_name: who.display_name, username: null, role: "worker" }
    : (qc.getQueryData<Session>(queryKeys.me)?.user ?? null);

  return (
    <div className="app work-app">
      <Header user={headerUser} home={here} />
      <main className="page page-wide">
        <WorkBody
          state={state}
          point={which}
          params={params}
          onSubmitted={onSubmitted}
          onAnswersChange={onAnswersChange}
          onPlatformPosted={onPlatformPosted}
          onAnother={() => start(true)}
          onRetry={() => start()}
        />
      </main>
    </div>
  );
}

function WorkBody({
  state,
  point,
  params,
  onSubmitted,
  onAnswersChange,
  onPlatformPosted,
  onAnother,
  onRetry,
}: {
  state: BootState | null;
  point: ReturnType<typeof whichPoint>;
  params: Record<string, string>;
  onSubmitted: (r: SubmitOut) => void;
  onAnswersChange: (answers: ReadonlyMap<number, LocalAnswer>) => void;
  onPlatformPosted: () => void;
  onAnother: () => void;
  onRetry: () => void;
}) {
  if (!state) return <Spinner label="Loading your task" />;
  switch (state.kind) {
    case "task":
      return (
        <LabelTask
          key={state.assignment.id}
          assignment={state.assignment}
          point={point}
          onSubmitted={onSubmitted}
          onAnswersChange={onAnswersChange}
        />
      );
    case "done":
      return (
        <CompletionScreen
          code={state.code}
          redirectUrl={state.redirectUrl}
          params={params}
          autoSubmit={!state.platformPosted}
          onPlatformPosted={onPlatformPosted}
          onAnother={onAnother}
        />
      );
    case "none":
      return (
        <div className="empty-state">
          <h1>No more work right now</h1>
          <p className="muted">Every part of this campaign is taken or done. Thank you!</p>
        </div>
      );
    case "paused":
      return (
        <div className="empty-state">
          <h1>This campaign is paused</h1>
          <p className="muted">{state.message}</p>
          <button type="button" className="button" onClick={onRetry}>
            Try again
          </button>
        </div>
      );
    case "closed":
      return (
        <div className="empty-state">
          <h1>This campaign has ended</h1>
          <p className="muted">{state.message}</p>
        </div>
      );
    case "signed-out":
      return (
        <div className="empty-state">
          <h1>Please open your task link again</h1>
          <p className="muted">Your session has ended. Answers you gave are kept on this computer and will be sent.</p>
        </div>
      );
    case "offline":
      return (
        <div className="empty-state">
          <h1>You are offline</h1>
          <p className="muted">The task cannot be loaded without a connection. Please try again when you are back online.</p>
          <button type="button" className="button" onClick={onRetry}>
            Try again
          </button>
        </div>
      );
    case "error":
      return (
        <div className="empty-state">
          <h1>The task could not be loaded</h1>
          <ErrorNotice error={state.error} />
          <button type="button" className="button" onClick={onRetry}>
            Try again
          </button>
        </div>
      );
  }
}
