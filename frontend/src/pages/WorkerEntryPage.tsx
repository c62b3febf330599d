import { useEffect, useRef, useState } from "react";
import { useNavigate, useParams, useSearchParams } from "react-router";
import { phase1Api } from "../api/phase1Api";
import { useWorkerLink } from "../api/queries";
import { ErrorNotice } from "../components/ErrorNotice";
import { Header } from "../components/Header";
import { Spinner } from "../components/Spinner";

/** Crowd workers arrive through a per-worker signed link; the token is exchanged for a session. */
export function WorkerEntryPage() {
  const { token = "" } = useParams();
  const link = useWorkerLink();
  const sent = useRef<string | null>(null);
  const { mutate } = link;
  // A personal link for a campaign (`?campaign=<token>`) goes on to that campaign's task page.
  const [search] = useSearchParams();
  const campaign = search.get("campaign");
  const navigate = useNavigate();
  const [campaignError, setCampaignError] = useState<unknown>(null);

  useEffect(() => {
    // Exactly one exchange per token, also under StrictMode's double effects.
    if (sent.current === token) return;
    sent.current = token;
    mutate(token);
  }, [token, mutate]);

  const user = link.data?.user ?? null;
  useEffect(() => {
    if (!user || !campaign) return;
    phase1Api.resolveCampaign(campaign).then(
      (c) => void navigate(`/work/${String(c.id)}`, { replace: true }),
      (err: unknown) => {
        setCampaignError(err);
      },
    );
  }, [user, campaign, navigate]);
  return (
    <div className="app">
      <Header user={user} />
      <main className="page">
        {link.isError || campaignError ? (
          <div className="empty-state">
            <h1>This link does not work</h1>
            <ErrorNotice error={link.error ?? campaignError} />
            <p className="muted">Please check that you copied the whole link, or ask for a new one.</p>
          </div>
        ) : user && !campaign ? (
          <div className="empty-state">
            <h1>Welcome, {user.display_name || user.username}</h1>
            <p className="muted">Your labelling tasks will appear here.</p>
          </div>
        ) : (
          <Spinner label="Signing you in" />
        )}
      </main>
    </div>
  );
}
