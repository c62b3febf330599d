import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useState, type SubmitEvent } from "react";
import { Link } from "react-router";
import { useGoldVideos } from "../../api/goldQueries";
import { screeningsApi, type Screening, type ScreeningAction } from "../../api/screeningsApi";
import { usersApi } from "../../api/usersApi";
import { copyText } from "../../copyText";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { GoldNav } from "./GoldNav";
import { fmt } from "./qualityFormat";

const screeningKeys = { all: ["gold", "screenings"] as const };

/**
 * `/gold/screenings` — screen a candidate refiner on gold before they get real work: the result
 * (within 2 px, mean error, visibility accuracy) against the threshold, then promote or reject.
 */
export function ScreeningsPage() {
  // The candidate refines while the admin watches: refreshed like the campaign progress.
  const screenings = useQuery({ queryKey: screeningKeys.all, queryFn: screeningsApi.list, refetchInterval: 10_000 });
  return (
    <div className="gold-page">
      <GoldNav />
      <div className="page-head">
        <div>
          <h1>Refiner screening</h1>
          <p className="muted">
            A candidate refines copies of gold videos in the normal player; until you promote them they get no real work. Make the
            account on the <Link to="/accounts">accounts page</Link> first, then screen it here and send the candidate the link.
          </p>
        </div>
      </div>
      <div className="campaigns-layout">
        <section className="card campaigns-list" aria-labelledby="screenings-title">
          <h2 id="screenings-title">Screenings</h2>
          {screenings.isPending && <Spinner label="Loading screenings" />}
          {screenings.isError && <ErrorNotice error={screenings.error} />}
          {screenings.data?.length === 0 && <p className="muted">No screening yet. Start one with the form.</p>}
          {screenings.data?.map((s) => <ScreeningCard key={s.id} s={s} />)}
        </section>
        <NewScreeningForm />
      </div>
    </div>
  );
}

function Verdict({ s }: { s: Screening }) {
  if (s.passed === null) {
    return (
      <span className="c-status c-status-paused">
        in progress: {s.submitted} of {s.tracks} {s.tracks === 1 ? "track" : "tracks"}
      </span>
    );
  }
  return s.passed ? <span className="c-status c-status-active">pass</span> : <span className="c-status screening-fail">fail</span>;
}

function ScreeningCard({ s }: { s: Screening }) {
  const qc = useQueryClient();
  const [copied, setCopied] = useState(false);
  const decide = useMutation({
    mutationFn: (action: ScreeningAction) => screeningsApi.decide(s.id, action),
    onSuccess: () => qc.invalidateQueries({ queryKey: screeningKeys.all }),
  });
  const who = s.candidate.display_name || s.candidate.username || `user ${String(s.candidate.id)}`;
  const titleId = `screening-${String(s.id)}`;
  return (
    <article className="screening" aria-labelledby={titleId}>
      <header className="screening-head">
        <h3 id={titleId}>{who}</h3>
        <Verdict s={s} />
        {s.decision && <span className={`c-status ${s.decision === "promoted" ? "c-status-active" : "screening-fail"}`}>{s.decision}</span>}
      </header>
      <table className="c-table" aria-label={`Result of ${who}`}>
        <thead>
          <tr>
            <th scope="col" className="num">Within 2 px</th>
            <th scope="col" className="num">Needed</th>
            <th scope="col" className="num">Mean error</th>
            <th scope="col" className="num">Visibility</th>
            <th scope="col" className="num">Tracks</th>
          </tr>
        </thead>
        <tbody>
          <tr>
            <td className="num">{fmt(s.within_2, 1, " %")}</td>
            <td className="num">{fmt(s.threshold * 100, 0, " %")}</td>
            <td className="num">{fmt(s.mean_error, 2, " px")}</td>
            <td className="num">{fmt(s.visibility_accuracy, 1, " %")}</td>
            <td className="num">
              {s.submitted} / {s.tracks}
            </td>
          </tr>
        </tbody>
      </table>
      <div className="screening-foot">
        <span className="muted small">
          Started {formatDate(s.created_at)} · queue {s.queue_name}
          {s.decided_at ? ` · decided ${formatDate(s.decided_at)}` : ""}
        </span>
        {s.decision === null && (
          <div className="c-actions">
            <button
              type="button"
              className="button button-quiet"
              onClick={() => {
                void copyText(s.link).then(setCopied);
              }}
            >
              {copied ? "Link copied" : "Copy link"}
            </button>
            <button
              type="button"
              className="button button-primary"
              disabled={!s.complete || decide.isPending}
              title={s.complete ? undefined : "once every track is submitted"}
              onClick={() => decide.mutate("promote")}
            >
              Promote
            </button>
            <button type="button" className="button button-danger" disabled={decide.isPending} onClick={() => decide.mutate("reject")}>
              Reject
            </button>
          </div>
        )}
      </div>
      {decide.isError && <ErrorNotice error={decide.error} />}
    </article>
  );
}

function NewScreeningForm() {
  const qc = useQueryClient();
  const gold = useGoldVideos();
  const refiners = useQuery({
    queryKey: ["users", "list", "refiner", "screening"],
    queryFn: () => usersApi.list({ roles: ["refiner"], limit: 200 }),
  });
  const [candidate, setCandidate] = useState<number | "">("");
  const [goldIds, setGoldIds] = useState<number[]>([]);
  const [percent, setPercent] = useState(80);
  const create = useMutation({
    mutationFn: () =>
      screeningsApi.create({ candidate_id: Number(candidate), gold_video_ids: goldIds, threshold: percent / 100 }),
    onSuccess: () => {
      setCandidate("");
      setGoldIds([]);
      return qc.invalidateQueries({ queryKey: screeningKeys.all });
    },
  });
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    create.mutate();
  };
  return (
    <form className="card campaign-form" onSubmit={submit} aria-labelledby="new-screening-title">
      <h2 id="new-screening-title">Screen a candidate</h2>
      <label className="field">
        <span>Candidate (a refiner account that has not refined yet)</span>
        <select value={candidate} onChange={(e) => setCandidate(e.target.value === "" ? "" : Number(e.target.value))} required>
          <option value="">Choose an account…</option>
          {refiners.data?.items.map((u) => (
            <option key={u.id} value={u.id}>
              {u.display_name || u.username}
              {u.username && u.display_name && u.display_name !== u.username ? ` (${u.username})` : ""}
            </option>
          ))}
        </select>
      </label>
      <fieldset className="video-picker">
        <legend>Gold videos of the screening</legend>
        {gold.isPending && <Spinner label="Loading gold videos" />}
        {gold.data?.length === 0 && (
          <p className="muted small">
            No gold videos yet: <Link to="/gold">import one</Link>.
          </p>
        )}
        <div className="video-picker-dataset">
          <ul>
            {gold.data?.map((v) => (
              <li key={v.video_id}>
                <label>
                  <input
                    type="checkbox"
                    checked={goldIds.includes(v.video_id)}
                    onChange={(e) =>
                      setGoldIds((ids) => (e.target.checked ? [...ids, v.video_id] : ids.filter((i) => i !== v.video_id)))
                    }
                  />
                  {v.name}{" "}
                  <span className="muted small">
                    {v.tracks} {v.tracks === 1 ? "track" : "tracks"} · {v.num_frames} frames
                  </span>
                </label>
              </li>
            ))}
          </ul>
        </div>
      </fieldset>
      <label className="field">
        <span>Pass at (% of points within 2 px)</span>
        <input type="number" min={1} max={100} value={percent} onChange={(e) => setPercent(Number(e.target.value))} required />
        <span className="c-hint">TAP-Vid&apos;s pipeline reached 80 %; the paper&apos;s refiners 88.3 %</span>
      </label>
      {create.isError && <ErrorNotice error={create.error} title="Not started:" />}
      {create.isSuccess && (
        <div role="status" className="notice notice-success">
          Screening of <strong>{create.data.candidate.username}</strong> started ({create.data.tracks} {create.data.tracks === 1 ? "track" : "tracks"}). Send them{" "}
          <code>{create.data.link}</code>
        </div>
      )}
      <button type="submit" className="button button-primary" disabled={candidate === "" || goldIds.length === 0 || create.isPending}>
        {create.isPending ? "Starting…" : "Start screening"}
      </button>
    </form>
  );
}
