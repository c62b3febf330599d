import { useMutation, useQuery, useQueryClient } from "@tanstack/react-query";
import { useEffect, useState } from "react";
import { refineApi, type ReviewTrack, type RevisionRef, type WirePoint } from "../../api/refineApi";
import type { TimelineRow } from "../../canvas/TimelineView";
import { comparisonRows } from "../../refine/timelineRows";
import { ErrorNotice } from "../../components/ErrorNotice";
import { formatDateTime } from "../../format";

export interface Compared {
  a: number;
  b: number;
  points: { a: WirePoint[]; b: WirePoint[] };
}

/** A track's history, a frame-by-frame comparison of two revisions, and the verdict. */
export function RevisionComparison({
  track,
  onCompare,
  onSeek,
  describe,
}: {
  track: ReviewTrack;
  onCompare: (c: Compared | null, rows: TimelineRow[]) => void;
  onSeek: (t: number) => void;
  describe: (r: RevisionRef) => string;
}) {
  const qc = useQueryClient();
  const history = useQuery({ queryKey: ["history", track.track_id], queryFn: () => refineApi.history(track.track_id) });
  const revisions = history.data?.revisions ?? [];
  const head = history.data?.head_revision_id ?? null;
  const [pick, setPick] = useState<{ a: number | null; b: number | null }>({ a: null, b: null });
  const b = pick.b ?? head;
  const headPhase = revisions.find((r) => r.id === b)?.phase ?? 0;
  const a = pick.a ?? [...revisions].reverse().find((r) => r.phase < headPhase)?.id ?? revisions[0]?.id ?? null;
  const comparison = useQuery({
    queryKey: ["compare", track.track_id, a, b],
    enabled: a !== null && b !== null && a !== b,
    queryFn: async () => {
      const [c, pa, pb] = await Promise.all([
        refineApi.compare(track.track_id, a ?? 0, b ?? 0),
        refineApi.revision(track.track_id, a ?? 0),
        refineApi.revision(track.track_id, b ?? 0),
      ]);
      return { c, points: { a: pa.points, b: pb.points } };
    },
  });
  useEffect(() => {
    const d = comparison.data;
    if (d && a !== null && b !== null) onCompare({ a, b, points: d.points }, comparisonRows(d.c));
    else onCompare(null, []);
  }, [comparison.data, a, b, onCompare]);

  const [comment, setComment] = useState("");
  const verdict = useMutation({
    mutationFn: (action: "accept" | "return") =>
      refineApi.review(track.track_id, { action, revision_id: b ?? 0, comment: action === "return" ? comment : "" }),
    onSuccess: () => {
      setComment("");
      return Promise.all([
        qc.invalidateQueries({ queryKey: ["history", track.track_id] }),
        qc.invalidateQueries({ queryKey: ["review"] }),
      ]);
    },
  });
  const c = comparison.data?.c;
  const changed = c
    ? c.moved_px
        .map((m, t) => ({ t, m, flip: c.flips[t] ?? 0 }))
        .filter((x) => (x.m !== null && x.m > 0.5) || x.flip !== 0)
    : [];
  return (
    <section className="card review-panel" aria-labelledby="history-title">
      <div className="review-panel-grid">
        <div>
          <h2 id="history-title">Track {track.track_id}: revisions</h2>
          {history.isPending && <p className="muted">Loading…</p>}
          {history.isError && <ErrorNotice error={history.error} />}
          <div className="table-scroll history-scroll">
            <table className="c-table history-table">
              <thead>
                <tr>
                  <th scope="col">A</th>
                  <th scope="col">B</th>
                  <th scope="col">Revision</th>
                  <th scope="col" />
                </tr>
              </thead>
              <tbody>
                {[...revisions].reverse().map((r) => (
                  <tr key={r.id}>
                    <td>
                      <input type="radio" name="rev-a" aria-label={`Compare from revision ${String(r.id)}`} checked={a === r.id} onChange={() => setPick((p) => ({ ...p, a: r.id }))} />
                    </td>
                    <td>
                      <input type="radio" name="rev-b" aria-label={`Compare to revision ${String(r.id)}`} checked={b === r.id} onChange={() => setPick((p) => ({ ...p, b: r.id }))} />
                    </td>
                    <td className="small">{describe(r)}</td>
                    <td className="small">
                      {r.id === history.data?.accepted_revision_id && <span className="pill pill-visible">accepted</span>}
                      {r.id === head && <span className="pill pill-hidden">newest</span>}
                    </td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
          {history.data && history.data.reviews.length > 0 && (
            <ul className="small review-events" aria-label="Review verdicts">
              {history.data.reviews.map((e) => (
                <li key={e.id}>
                  {formatDateTime(e.created_at)}: {e.reviewer ?? "?"} {e.action === "accept" ? "accepted" : "returned"} revision {e.revision_id}
                  {e.comment ? ` — “${e.comment}”` : ""}
                </li>
              ))}
            </ul>
          )}
        </div>
        <div>
          <h2>
            Revision {b ?? "—"} against {a ?? "—"}
          </h2>
          {comparison.isError && <ErrorNotice error={comparison.error} />}
          {c && (
            <>
              <p className="compare-summary" data-testid="compare-summary">
                {c.frames_moved} {c.frames_moved === 1 ? "frame" : "frames"} moved by more than ½ px (mean {c.mean_moved_px?.toFixed(2) ?? "—"} px, max {c.max_moved_px?.toFixed(2) ?? "—"} px over the
                frames visible in both); {c.flips_to_hidden} made hidden, {c.flips_to_visible} made visible.
              </p>
              <div className="table-scroll changed-scroll">
                <table className="c-table changed-table">
                  <thead>
                    <tr>
                      <th scope="col" className="num">Frame</th>
                      <th scope="col" className="num">Moved (px)</th>
                      <th scope="col">Visibility</th>
                    </tr>
                  </thead>
                  <tbody>
                    {changed.slice(0, 200).map((x) => (
                      <tr key={x.t} className="clickable" onClick={() => onSeek(x.t)}>
                        <td className="num">{x.t + 1}</td>
                        <td className="num">{x.m === null ? "—" : x.m.toFixed(2)}</td>
                        <td>{x.flip === 1 ? "visible → hidden" : x.flip === 2 ? "hidden → visible" : ""}</td>
                      </tr>
                    ))}
                  </tbody>
                </table>
              </div>
            </>
          )}
          <div className="verdict">
            <label className="field">
              Comment for the refiner (needed to return the track)
              <textarea value={comment} onChange={(e) => setComment(e.target.value)} rows={2} maxLength={4000} />
            </label>
            {verdict.isError && <ErrorNotice error={verdict.error} />}
            {verdict.isSuccess && (
              <div className="notice notice-success" role="status">
                {verdict.data.action === "accept" ? `Revision ${String(verdict.data.revision_id)} accepted.` : "Returned to the refiner with your comment."}
              </div>
            )}
            <div className="row-actions">
              <button type="button" className="button button-primary" disabled={b === null || verdict.isPending} onClick={() => verdict.mutate("accept")}>
                Accept revision {b ?? ""}
              </button>
              <button type="button" className="button" disabled={b === null || !comment.trim() || verdict.isPending} onClick={() => verdict.mutate("return")}>
                Return to refiner
              </button>
            </div>
          </div>
        </div>
      </div>
    </section>
  );
}
