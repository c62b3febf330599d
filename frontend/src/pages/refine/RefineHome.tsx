import { useMutation, useQuery } from "@tanstack/react-query";
import { Link, useNavigate } from "react-router";
import { refineApi, type HomeItem } from "../../api/refineApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDateTime } from "../../format";

const STATE_LABEL: Record<HomeItem["state"], string> = {
  active: "In progress",
  expired: "Lease ran out — open to continue",
  submitted: "Submitted",
  returned: "Returned by review",
};

/** `/refine` — a refiner's work: tracks in progress, returned with a comment, and the queues. */
export function RefineHome() {
  const navigate = useNavigate();
  const home = useQuery({ queryKey: ["refine", "home"], queryFn: refineApi.home });
  const start = useMutation({
    mutationFn: (queueId: number) => refineApi.next(queueId),
    onSuccess: (a) => {
      if (a) void navigate(`/refine/a/${String(a.id)}`);
    },
  });
  if (home.isPending) return <Spinner label="Loading your work" />;
  if (home.isError) return <ErrorNotice error={home.error} />;
  const { items, queues } = home.data;
  const open = items.filter((i) => i.state !== "submitted");
  const done = items.filter((i) => i.state === "submitted");
  return (
    <div className="refine-home">
      <div className="page-head">
        <div>
          <h1>Refinement</h1>
          <p className="muted">Play, scrub and correct tracks, one video after another. Everything you change is saved as you go.</p>
        </div>
      </div>
      {start.isError && <ErrorNotice error={start.error} />}
      {start.isSuccess && start.data === undefined && <div className="notice">Nothing is left in that queue for you.</div>}
      <section className="card refine-section" aria-labelledby="queues-title">
        <h2 id="queues-title">Queues</h2>
        {queues.length === 0 ? (
          <p className="muted">No refinement queue yet. An admin creates one and queues tracks for it.</p>
        ) : (
          <table className="table">
            <thead>
              <tr>
                <th>Queue</th>
                <th>Tracks waiting for you</th>
                <th />
              </tr>
            </thead>
            <tbody>
              {queues.map((q) => (
                <tr key={q.queue_id}>
                  <td>
                    {q.name}
                    {q.status !== "active" && <span className="muted small"> (paused)</span>}
                  </td>
                  <td>{q.available}</td>
                  <td>
                    <button
                      type="button"
                      className="button button-primary"
                      disabled={start.isPending || (q.available === 0 && !open.some((i) => i.queue_id === q.queue_id))}
                      onClick={() => start.mutate(q.queue_id)}
                    >
                      {open.some((i) => i.queue_id === q.queue_id) ? "Continue" : "Start refining"}
                    </button>
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
        )}
      </section>
      <section className="card refine-section" aria-labelledby="mine-title">
        <h2 id="mine-title">My tracks</h2>
        {open.length === 0 && done.length === 0 && <p className="muted">Nothing yet: start a queue above.</p>}
        {open.length > 0 && (
          <ul className="work-list">
            {open.map((i) => (
              <li key={`${String(i.task_id)}-${String(i.lease_id)}`} className={`work-item work-${i.state}`}>
                <div>
                  <strong>Track {i.track_id}</strong> · {i.video_name} · phase {i.phase}
                  <div className="small muted">
                    {STATE_LABEL[i.state]} · {formatDateTime(i.updated_at)}
                  </div>
                  {i.comment && <blockquote className="review-comment">“{i.comment}”</blockquote>}
                </div>
                {i.lease_id !== null ? (
                  <Link className="button" to={`/refine/a/${String(i.lease_id)}`}>
                    Open
                  </Link>
                ) : (
                  <button type="button" className="button" onClick={() => start.mutate(i.queue_id)}>
                    Open
                  </button>
                )}
              </li>
            ))}
          </ul>
        )}
        {done.length > 0 && (
          <>
            <h3>Submitted</h3>
            <ul className="work-list">
              {done.map((i) => (
                <li key={`${String(i.task_id)}-${String(i.lease_id)}`} className="work-item work-submitted">
                  <div>
                    Track {i.track_id} · {i.video_name} · phase {i.phase}
                    <div className="small muted">Submitted {formatDateTime(i.updated_at)} (read-only)</div>
                  </div>
                  {i.lease_id !== null && (
                    <Link className="button button-quiet" to={`/refine/a/${String(i.lease_id)}`}>
                      View
                    </Link>
                  )}
                </li>
              ))}
            </ul>
          </>
        )}
      </section>
    </div>
  );
}
