import { useState, type SubmitEvent } from "react";
import { Link, useLocation, useNavigate, useParams } from "react-router";
import {
  useCampaign,
  useCampaignProgress,
  useCreateCampaignWorker,
  useDeleteCampaign,
  useSetCampaignStatus,
} from "../../api/campaignQueries";
import { campaignUrls, type Campaign, type CampaignProgress } from "../../api/campaignsApi";
import { ConfirmButton } from "../../components/ConfirmButton";
import { ErrorNotice } from "../../components/ErrorNotice";
import { DeleteControl } from "../../components/ManageControls";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { formatDuration, segmentLabel } from "./campaignFormat";
import { CopyField, Meter, StatusBadge } from "./parts";

interface CreatedState {
  created?: { tasks: number; tracks: number; skipped: number; goldTasks?: number; warnings?: string[] };
}

/** `/campaigns/:campaignId` — progress per video and per worker, links, payment sheet. */
export function CampaignPage() {
  const { campaignId = "" } = useParams();
  const campaign = useCampaign(campaignId);
  if (campaign.isPending) return <Spinner label="Loading campaign" />;
  if (campaign.isError) return <ErrorNotice error={campaign.error} />;
  return <CampaignView campaign={campaign.data} />;
}

function CampaignView({ campaign: c }: { campaign: Campaign }) {
  const progress = useCampaignProgress(c.id);
  const setStatus = useSetCampaignStatus(c.id);
  const remove = useDeleteCampaign(c.id);
  const navigate = useNavigate();
  const created = (useLocation().state as CreatedState | null)?.created;
  const paused = c.status === "paused";
  const closed = c.status === "closed";
  return (
    <div className="campaign-page">
      <nav className="breadcrumb" aria-label="Breadcrumb">
        <Link to="/campaigns">Campaigns</Link> <span aria-hidden="true">/</span>
      </nav>
      <div className="page-head">
        <div>
          <h1>
            {c.name} <StatusBadge status={c.status} />
          </h1>
          <p className="muted small">
            {c.video_ids.length} {c.video_ids.length === 1 ? "video" : "videos"} · segments: {segmentLabel(c.segment_length)} · k ={" "}
            {c.redundancy} · lease {formatDuration(c.lease_seconds)} · first answer within{" "}
            {formatDuration(Math.min(c.first_answer_seconds, c.lease_seconds))} · gold {Math.round(c.gold_share * 100)}%
            {c.min_seconds_per_frame > 0 ? ` · at least ${String(c.min_seconds_per_frame)} s per frame` : ""}
            {c.require_platform_ids ? " · platform ids required" : ""} · created {formatDate(c.created_at)}
          </p>
        </div>
        <div className="c-actions">
          {c.gold_video_ids.length > 0 && (
            <Link className="button" to={`/campaigns/${String(c.id)}/quality`}>
              Gold quality
            </Link>
          )}
          {!closed && (
            <button
              type="button"
              className={`button${paused ? " button-primary" : ""}`}
              disabled={setStatus.isPending}
              onClick={() => setStatus.mutate(paused ? "active" : "paused")}
            >
              {paused ? "Resume campaign" : "Pause campaign"}
            </button>
          )}
          {closed ? (
            <button type="button" className="button" disabled={setStatus.isPending} onClick={() => setStatus.mutate("active")}>
              Reopen campaign
            </button>
          ) : (
            <ConfirmButton
              label="Close campaign"
              question="No new work for anyone; workers holding a segment may finish it."
              confirmLabel="Close"
              danger={false}
              disabled={setStatus.isPending}
              onConfirm={() => setStatus.mutate("closed")}
            />
          )}
          <DeleteControl
            what="campaign"
            consequence={`“${c.name}” with its segments, assignments and answers (the tracks' revisions stay)`}
            pending={remove.isPending}
            error={remove.error}
            onDelete={(force) => remove.mutate(force, { onSuccess: () => void navigate("/campaigns", { replace: true }) })}
          />
        </div>
      </div>
      {setStatus.isError && <ErrorNotice error={setStatus.error} />}
      {created && (
        <div className="notice notice-success" role="status">
          Campaign created: {created.tasks} {created.tasks === 1 ? "segment" : "segments"} over {created.tracks}{" "}
          {created.tracks === 1 ? "track" : "tracks"}
          {created.skipped > 0 ? ` (${String(created.skipped)} skipped: nothing to label)` : ""}
          {created.goldTasks ? `, and ${String(created.goldTasks)} gold segments mixed in` : ""}.
        </div>
      )}
      {created?.warnings && created.warnings.length > 0 && (
        <div className="notice notice-warning" role="alert">
          Workers could tell gold apart:
          <ul className="warnings" aria-label="Gold warnings">
            {created.warnings.map((w) => (
              <li key={w}>{w}</li>
            ))}
          </ul>
        </div>
      )}

      <section className="card c-links" aria-labelledby="links-title">
        <h2 id="links-title">Links for workers</h2>
        <CopyField label="Campaign link" value={c.link} />
        <p className="muted small">
          Give this link to the crowd platform. MTurk adds <code>workerId</code>, <code>assignmentId</code>, <code>hitId</code>{" "}
          and <code>turkSubmitTo</code> itself; for Prolific append <code>?PROLIFIC_PID={"{{%PROLIFIC_PID%}}"}</code>. Completion
          code: <code>{c.completion_code}</code>
          {c.redirect_url ? (
            <>
              {" "}
              · redirect: <code>{c.redirect_url}</code>
            </>
          ) : null}
        </p>
        <PersonalLinkForm campaignId={c.id} />
      </section>

      <PaymentsCard campaign={c} />

      {progress.isPending && <Spinner label="Loading progress" />}
      {progress.isError && <ErrorNotice error={progress.error} />}
      {progress.data && <ProgressTables progress={progress.data} />}
    </div>
  );
}

/** The payment sheet's downloads, and what its Approve column means. */
function PaymentsCard({ campaign: c }: { campaign: Campaign }) {
  return (
    <section className="card c-links c-payments" aria-labelledby="payments-title">
      <h2 id="payments-title">Payments</h2>
      <div className="c-downloads">
        <a className="button button-primary" href={campaignUrls.paymentsCsv(c.id)} download>
          Download payment sheet (CSV)
        </a>
        <a className="button" href={campaignUrls.paymentsCsv(c.id, "mturk")} download>
          MTurk approval file
        </a>
        <a className="button" href={campaignUrls.paymentsCsv(c.id, "prolific")} download>
          Prolific rows
        </a>
        <a className="button button-quiet" href={campaignUrls.workersCsv(c.id)} download>
          Work per person (CSV)
        </a>
      </div>
      <p className="muted small">
        One row per platform assignment: MTurk&apos;s <code>AssignmentId</code>, <code>HITId</code>, <code>WorkerId</code> or
        Prolific&apos;s <code>PROLIFIC_PID</code>, <code>SESSION_ID</code>, <code>STUDY_ID</code>, the completion code shown, the
        answers and the time. <code>Approve</code> has an <code>x</code> for submitted work that passes the checks
        {c.min_seconds_per_frame > 0 ? ` (at least ${String(c.min_seconds_per_frame)} s per frame` : " (no minimum time per frame is set"}
        {c.gold_video_ids.length > 0 ? "; half the gold frames within 16 px)" : ")"}; flagged rows say why in{" "}
        <code>flags</code> and are left for you: put a reason in <code>Reject</code> or an <code>x</code> in{" "}
        <code>Approve</code>, then upload the file to MTurk&apos;s batch results (&ldquo;Upload CSV&rdquo;).
      </p>
    </section>
  );
}

function PersonalLinkForm({ campaignId }: { campaignId: number }) {
  const [name, setName] = useState("");
  const create = useCreateCampaignWorker(campaignId);
  const [links, setLinks] = useState<{ name: string; link: string }[]>([]);
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const n = name.trim();
    if (!n) return;
    create.mutate(n, {
      onSuccess: (w) => {
        setLinks((prev) => [{ name: w.display_name, link: w.link }, ...prev]);
        setName("");
      },
    });
  };
  return (
    <div className="c-personal">
      <form className="c-personal-form" onSubmit={submit} aria-label="New personal worker link">
        <label className="field-inline">
          <span>Personal link for</span>
          <input value={name} onChange={(e) => setName(e.target.value)} placeholder="worker name" maxLength={128} required />
        </label>
        <button type="submit" className="button" disabled={create.isPending || !name.trim()}>
          Create personal link
        </button>
      </form>
      {create.isError && <ErrorNotice error={create.error} />}
      {links.map((l) => (
        <CopyField key={l.link} label={`Link for ${l.name}`} value={l.link} />
      ))}
    </div>
  );
}

function ProgressTables({ progress }: { progress: CampaignProgress }) {
  const totals = progress.videos.reduce(
    (t, v) => ({
      tracks: t.tracks + v.tracks,
      done: t.done + v.tracks_done,
      slots: t.slots + v.slots,
      submitted: t.submitted + v.slots_submitted,
      leases: t.leases + v.active_leases,
    }),
    { tracks: 0, done: 0, slots: 0, submitted: 0, leases: 0 },
  );
  return (
    <>
      <div className="c-summary">
        <div className="card c-stat">
          <span className="c-stat-value">{totals.done} / {totals.tracks}</span>
          <span className="muted small">tracks consolidated</span>
        </div>
        <div className="card c-stat">
          <span className="c-stat-value">{totals.submitted} / {totals.slots}</span>
          <span className="muted small">segment slots submitted</span>
        </div>
        <div className="card c-stat">
          <span className="c-stat-value">{totals.leases}</span>
          <span className="muted small">workers labelling now</span>
        </div>
        <div className="card c-stat">
          <span className="c-stat-value">{progress.workers.length}</span>
          <span className="muted small">workers so far</span>
        </div>
      </div>

      <section className="card c-section" aria-labelledby="videos-title">
        <h2 id="videos-title">Progress per video</h2>
        <div className="table-scroll">
          <table className="c-table">
            <thead>
              <tr>
                <th scope="col">Video</th>
                <th scope="col">Tracks done</th>
                <th scope="col">Slots submitted</th>
                <th scope="col" className="num">Segments</th>
                <th scope="col" className="num">Active leases</th>
              </tr>
            </thead>
            <tbody>
              {progress.videos.map((v) => (
                <tr key={v.video_id}>
                  <th scope="row">
                    <Link to={`/videos/${String(v.video_id)}`}>{v.name}</Link>
                    {v.gold && <span className="c-status c-status-gold"> gold</span>}
                  </th>
                  <td>
                    <Meter value={v.tracks_done} max={v.tracks} label={`Tracks done in ${v.name}`} />
                  </td>
                  <td>
                    <Meter value={v.slots_submitted} max={v.slots} label={`Slots submitted in ${v.name}`} />
                  </td>
                  <td className="num">{v.segments}</td>
                  <td className="num">{v.active_leases}</td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      </section>

      <section className="card c-section" aria-labelledby="workers-title">
        <h2 id="workers-title">Workers</h2>
        {progress.workers.length === 0 ? (
          <p className="muted">Nobody has started yet.</p>
        ) : (
          <div className="table-scroll">
            <table className="c-table">
              <thead>
                <tr>
                  <th scope="col">Worker</th>
                  <th scope="col">Platform</th>
                  <th scope="col" className="num">Answers</th>
                  <th scope="col" className="num">Segments submitted</th>
                  <th scope="col" className="num">Active leases</th>
                  <th scope="col" className="num">Time working</th>
                  <th scope="col" className="num">Median per answer</th>
                  <th scope="col" className="num">Gold: within 2 px</th>
                  <th scope="col" className="num">Gold: mean error</th>
                </tr>
              </thead>
              <tbody>
                {progress.workers.map((w) => (
                  <tr key={w.user_id}>
                    <th scope="row">{w.display_name}</th>
                    <td>{w.platform ? `${w.platform}${w.external_id ? ` · ${w.external_id}` : ""}` : "personal link"}</td>
                    <td className="num">{w.answers}</td>
                    <td className="num">{w.segments_submitted}</td>
                    <td className="num">{w.active_leases}</td>
                    <td className="num">{formatDuration(w.seconds_working)}</td>
                    <td className="num">{w.median_seconds_per_answer === null ? "—" : `${w.median_seconds_per_answer.toFixed(1)} s`}</td>
                    <td className="num">{w.gold_within_2 === null ? "—" : `${w.gold_within_2.toFixed(1)} %`}</td>
                    <td className="num">{w.gold_mean_error === null ? "—" : `${w.gold_mean_error.toFixed(2)} px`}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        )}
      </section>
    </>
  );
}
