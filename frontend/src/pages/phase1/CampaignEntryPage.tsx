import { useQueryClient } from "@tanstack/react-query";
import { useEffect, useRef, useState } from "react";
import { useNavigate, useParams, useSearchParams } from "react-router";
import { phase1Api } from "../../api/phase1Api";
import { queryKeys } from "../../api/queries";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Header } from "../../components/Header";
import { Spinner } from "../../components/Spinner";
import { isMturkPreview, platformParams, workPath } from "../../phase1/platform";
import { Instructions } from "./Instructions";

/**
 * `/c/:token` — the campaign link a crowd platform opens, with its worker id in the query string
 * (MTurk workerId/assignmentId/hitId/turkSubmitTo, Prolific PROLIFIC_PID). The ids are exchanged
 * for a session, then the worker goes straight to the task.
 */
export function CampaignEntryPage() {
  const { token = "" } = useParams();
  const [search] = useSearchParams();
  const [params] = useState(() => platformParams(search));
  const preview = isMturkPreview(params);
  const navigate = useNavigate();
  const qc = useQueryClient();
  const [error, setError] = useState<unknown>(null);
  const sent = useRef(false);

  useEffect(() => {
    // One exchange per page, also under StrictMode's double effects.
    if (preview || sent.current) return;
    sent.current = true;
    phase1Api.enter(token, params).then(
      (r) => {
        qc.setQueryData(queryKeys.me, { user: r.user, csrf_token: r.csrf_token });
        void navigate(workPath(r.campaign.id, params), { replace: true });
      },
      (err: unknown) => {
        setError(err);
      },
    );
  }, [token, params, preview, navigate, qc]);

  return (
    <div className="app">
      <Header user={null} />
      <main className="page">
        {preview ? (
          <div className="preview">
            <div className="empty-state">
              <h1>Track a point through a video</h1>
              <p className="muted">Accept this HIT to start. Here is what you will do:</p>
            </div>
            <Instructions open />
          </div>
        ) : error ? (
          <div className="empty-state">
            <h1>This link does not work</h1>
            <ErrorNotice error={error} />
            <p className="muted">Please open the task again from your crowd platform, or ask for a new link.</p>
          </div>
        ) : (
          <Spinner label="Opening your task" />
        )}
      </main>
    </div>
  );
}
