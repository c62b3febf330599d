import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useState } from "react";
import { Link, useParams } from "react-router";
import { api } from "../../api/endpoints";
import { queueKeys, refineApi } from "../../api/refineApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";

/** `/refine/queues/:queueId` — a queue's progress per video and refiner, queueing more videos. */
export function QueuePage() {
  const { queueId = "" } = useParams();
  const id = Number(queueId);
  const qc = useQueryClient();
  const queue = useQuery({ queryKey: queueKeys.one(id), queryFn: () => refineApi.queue(id), refetchInterval: 5000 });
  const datasets = useQuery({ queryKey: ["datasets"], queryFn: api.datasets.list });
  const [datasetId, setDatasetId] = useState<number | "">("");
  const refresh = () => qc.invalidateQueries({ queryKey: queueKeys.one(id) });
  const enqueue = useMutation({
    mutationFn: () => refineApi.enqueue(id, { dataset_ids: datasetId === "" ? [] : [datasetId] }),
    onSuccess: refresh,
  });
  const pause = useMutation({
    mutationFn: (status: "active" | "paused") => refineApi.updateQueue(id, { status }),
    onSuccess: refresh,
  });
  const assist = useMutation({
    mutationFn: (on: boolean) => refineApi.updateQueue(id, { assist_enabled: on }),
    onSuccess: refresh,
  });
  const challenge = useMutation({
    mutationFn: (v: { videoId: number; on: boolean }) => refineApi.setChallenging(v.videoId, v.on),
    onSuccess: refresh,
  });
  if (queue.isPending) return <Spinner label="Loading the queue" />;
  if (queue.isError) return <ErrorNotice error={queue.error} />;
  const q = queue.data;
  return (
    <div className="refine-home">
      <div className="page-head">
        <div>
          <p className="breadcrumb">
            <Link to="/refine/queues">Refinement queues</Link> /
          </p>
          <h1>{q.name}</h1>
          <p className="muted">
            {q.tasks} tracks: {q.open} waiting, {q.active} being refined, {q.done} done · status {q.status}
            {q.gold_video_ids.length > 0 &&
              ` · ${String(q.gold_video_ids.length)} gold ${q.gold_video_ids.length === 1 ? "video" : "videos"} at ${String(Math.round(q.gold_share * 100))} %`}
          </p>
        </div>
        <div className="page-actions">
          <label className="field-inline" title="Off by default: ITTO's tracks are purely human. Proposals stay marked machine-made until a refiner confirms them.">
            <input type="checkbox" checked={q.assist_enabled} disabled={assist.isPending} onChange={(e) => assist.mutate(e.target.checked)} />
            Track assist (optical-flow proposals between the refiner's keyframes)
          </label>
          <button type="button" className="button" onClick={() => pause.mutate(q.status === "active" ? "paused" : "active")}>
            {q.status === "active" ? "Pause" : "Resume"}
          </button>
        </div>
      </div>
      {q.gold_warnings.length > 0 && (
        <div className="notice notice-warning" role="alert">
          Refiners could tell gold apart:
          <ul className="warnings" aria-label="Gold warnings">
            {q.gold_warnings.map((w) => (
              <li key={w}>{w}</li>
            ))}
          </ul>
        </div>
      )}
      {(enqueue.isError || challenge.isError || pause.isError || assist.isError) && (
        <ErrorNotice error={enqueue.error ?? challenge.error ?? pause.error ?? assist.error} />
      )}
      <section className="card refine-section" aria-labelledby="videos-title">
        <h2 id="videos-title">Videos</h2>
        {q.videos.length === 0 ? (
          <p className="muted">No tracks queued yet.</p>
        ) : (
          <div className="table-scroll">
            <table className="c-table">
              <thead>
                <tr>
                  <th scope="col">Video</th>
                  <th scope="col" className="num">Tracks</th>
                  <th scope="col" className="num">Waiting</th>
                  <th scope="col" className="num">Being refined</th>
                  <th scope="col" className="num">Done</th>
                  <th scope="col" className="num">Phase 3</th>
                  <th scope="col">Challenging</th>
                  <th scope="col" />
                </tr>
              </thead>
              <tbody>
                {q.videos.map((v) => (
                  <tr key={v.video_id}>
                    <th scope="row">
                      {v.name}
                      {v.gold && <span className="c-status c-status-gold">gold</span>}
                    </th>
                    <td className="num">{v.tasks}</td>
                    <td className="num">{v.open}</td>
                    <td className="num">{v.active}</td>
                    <td className="num">{v.done}</td>
                    <td className="num">{v.phase3}</td>
                    <td>
                      <label className="field-inline">
                        <input
                          type="checkbox"
                          checked={v.challenging}
                          onChange={(e) => challenge.mutate({ videoId: v.video_id, on: e.target.checked })}
                        />
                        phase 3
                      </label>
                    </td>
                    <td>
                      <Link to={`/videos/${String(v.video_id)}/review`}>Review</Link>
                    </td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        )}
        <form
          className="inline-form"
          onSubmit={(e) => {
            e.preventDefault();
            enqueue.mutate();
          }}
        >
          <label className="field-inline">
            Queue the tracks of
            <select value={datasetId} onChange={(e) => setDatasetId(e.target.value === "" ? "" : Number(e.target.value))}>
              <option value="">choose a dataset</option>
              {datasets.data?.map((d) => (
                <option key={d.id} value={d.id}>
                  {d.name}
                </option>
              ))}
            </select>
          </label>
          <button type="submit" className="button" disabled={datasetId === "" || enqueue.isPending}>
            Queue
          </button>
          {enqueue.isSuccess && (
            <span className="small muted" role="status">
              {enqueue.data.queued} queued
              {Object.entries(enqueue.data.skipped)
                .map(([why, n]) => `; ${String(n)} skipped: ${why}`)
                .join("")}
            </span>
          )}
        </form>
      </section>
      <section className="card refine-section" aria-labelledby="refiners-title">
        <h2 id="refiners-title">Refiners</h2>
        {q.refiners.length === 0 ? (
          <p className="muted">Nobody has taken a track yet.</p>
        ) : (
          <table className="c-table">
            <thead>
              <tr>
                <th scope="col">Refiner</th>
                <th scope="col" className="num">Refining now</th>
                <th scope="col" className="num">Submitted</th>
              </tr>
            </thead>
            <tbody>
              {q.refiners.map((r) => (
                <tr key={r.user_id}>
                  <th scope="row">{r.name}</th>
                  <td className="num">{r.active}</td>
                  <td className="num">{r.submitted}</td>
                </tr>
              ))}
            </tbody>
          </table>
        )}
      </section>
    </div>
  );
}
