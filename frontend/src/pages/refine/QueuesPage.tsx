import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useState } from "react";
import { Link } from "react-router";
import { api } from "../../api/endpoints";
import { useGoldVideos } from "../../api/goldQueries";
import { queueKeys, refineApi } from "../../api/refineApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";

/** `/refine/queues` — admins: refinement queues (phase 2 and 3), making one, queueing tracks. */
export function QueuesPage() {
  const queues = useQuery({ queryKey: queueKeys.all, queryFn: refineApi.queues });
  return (
    <div className="refine-home">
      <div className="page-head">
        <div>
          <h1>Refinement queues</h1>
          <p className="muted">
            Phase 2: expert refiners correct each track frame by frame, starting from its phase-1 consensus (or an imported track). Videos you
            flag as challenging get a second pass (phase 3) by another refiner.
          </p>
        </div>
      </div>
      <div className="campaigns-layout">
        <section className="card refine-section" aria-labelledby="queues-list-title">
          <h2 id="queues-list-title">Queues</h2>
          {queues.isPending && <Spinner label="Loading queues" />}
          {queues.isError && <ErrorNotice error={queues.error} />}
          {queues.data?.length === 0 && <p className="muted">No queue yet: make one with the form.</p>}
          {queues.data && queues.data.length > 0 && (
            <table className="c-table">
              <thead>
                <tr>
                  <th scope="col">Name</th>
                  <th scope="col">Status</th>
                  <th scope="col" className="num">Gold</th>
                  <th scope="col" className="num">Tracks</th>
                  <th scope="col" className="num">Waiting</th>
                  <th scope="col" className="num">Being refined</th>
                  <th scope="col" className="num">Done</th>
                  <th scope="col">Created</th>
                </tr>
              </thead>
              <tbody>
                {queues.data.map((q) => (
                  <tr key={q.id}>
                    <th scope="row">
                      <Link to={`/refine/queues/${String(q.id)}`}>{q.name}</Link>
                    </th>
                    <td>
                      {q.status}
                      {q.kind === "screening" && <span className="c-status c-status-gold">screening</span>}
                    </td>
                    <td className="num">{q.gold_video_ids.length > 0 ? `${String(Math.round(q.gold_share * 100))} %` : "—"}</td>
                    <td className="num">{q.tasks}</td>
                    <td className="num">{q.open}</td>
                    <td className="num">{q.active}</td>
                    <td className="num">{q.done}</td>
                    <td className="nowrap">{formatDate(q.created_at)}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          )}
        </section>
        <NewQueueForm />
      </div>
    </div>
  );
}

function NewQueueForm() {
  const qc = useQueryClient();
  const [name, setName] = useState("");
  const [leaseMinutes, setLeaseMinutes] = useState(30);
  const [datasetId, setDatasetId] = useState<number | "">("");
  const [goldIds, setGoldIds] = useState<number[]>([]);
  const [goldPercent, setGoldPercent] = useState(10);
  const datasets = useQuery({ queryKey: ["datasets"], queryFn: api.datasets.list });
  const gold = useGoldVideos();
  const create = useMutation({
    mutationFn: async () => {
      const q = await refineApi.createQueue({
        name: name.trim(),
        lease_seconds: leaseMinutes * 60,
        ...(goldIds.length > 0 ? { gold_video_ids: goldIds, gold_share: goldPercent / 100 } : {}),
      });
      const queued = datasetId === "" ? null : await refineApi.enqueue(q.id, { dataset_ids: [datasetId] });
      return { q, queued };
    },
    onSuccess: () => {
      setName("");
      setGoldIds([]);
      return qc.invalidateQueries({ queryKey: queueKeys.all });
    },
  });
  return (
    <form
      className="card refine-section"
      aria-labelledby="new-queue-title"
      onSubmit={(e) => {
        e.preventDefault();
        create.mutate();
      }}
    >
      <h2 id="new-queue-title">New queue</h2>
      <label className="field">
        Name
        <input type="text" value={name} onChange={(e) => setName(e.target.value)} required maxLength={128} />
      </label>
      <label className="field">
        Lease (minutes a refiner holds a track without saving)
        <input type="number" min={1} max={10080} value={leaseMinutes} onChange={(e) => setLeaseMinutes(Number(e.target.value))} />
      </label>
      <label className="field">
        Queue every track of a dataset
        <select value={datasetId} onChange={(e) => setDatasetId(e.target.value === "" ? "" : Number(e.target.value))}>
          <option value="">(none now: add videos later)</option>
          {datasets.data?.map((d) => (
            <option key={d.id} value={d.id}>
              {d.name}
            </option>
          ))}
        </select>
      </label>
      {gold.data && gold.data.length > 0 && (
        <fieldset className="video-picker">
          <legend>Gold videos</legend>
          <p className="c-hint">mixed in unseen, a whole video at a time, at the gold share</p>
          <div className="video-picker-dataset">
          <ul>
            {gold.data.map((v) => (
              <li key={v.video_id}>
                <label>
                  <input
                    type="checkbox"
                    checked={goldIds.includes(v.video_id)}
                    onChange={(e) =>
                      setGoldIds((ids) => (e.target.checked ? [...ids, v.video_id] : ids.filter((i) => i !== v.video_id)))
                    }
                  />
                  {v.name} <span className="muted small">{v.dataset_name}</span>
                </label>
              </li>
            ))}
          </ul>
          </div>
        </fieldset>
      )}
      {goldIds.length > 0 && (
        <label className="field">
          Gold share (% of the videos a refiner starts)
          <input type="number" min={1} max={100} value={goldPercent} onChange={(e) => setGoldPercent(Number(e.target.value))} />
        </label>
      )}
      {create.isError && <ErrorNotice error={create.error} />}
      {create.isSuccess && (
        <div className="notice notice-success" role="status">
          Queue “{create.data.q.name}” made
          {create.data.queued ? `: ${String(create.data.queued.queued)} tracks queued` : ""}
          {create.data.queued && Object.keys(create.data.queued.skipped).length > 0
            ? ` (skipped: ${Object.entries(create.data.queued.skipped)
                .map(([why, n]) => `${String(n)} ${why}`)
                .join("; ")})`
            : ""}
          .
        </div>
      )}
      <button type="submit" className="button button-primary" disabled={create.isPending || !name.trim()}>
        Create queue
      </button>
    </form>
  );
}
