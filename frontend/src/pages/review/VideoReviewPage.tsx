import { useMutation, useQueryClient } from "@tanstack/react-query";
import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import { Link, useParams } from "react-router";
import { mediaUrls } from "../../api/endpoints";
import { refineApi, type ReviewTrack } from "../../api/refineApi";
import type { TimelineRow } from "../../canvas/TimelineView";
import { drawnTrack, trackColour } from "../../canvas/trackDraw";
import { ErrorNotice } from "../../components/ErrorNotice";
import { HelpOverlay } from "../../components/HelpOverlay";
import { PlayerCanvas, type PlayerControls } from "../../components/PlayerCanvas";
import { Spinner } from "../../components/Spinner";
import { TimelineCanvas } from "../../components/TimelineCanvas";
import { formatDateTime } from "../../format";
import { useKeymap } from "../../hooks/useKeymap";
import { drawnReviewTracks, tracksWithRevision, useVideoReview } from "../../hooks/useVideoTracks";
import { TIMELINE_COLOURS } from "../../refine/timelineRows";
import { RevisionComparison, type Compared } from "./RevisionComparison";

/** `/videos/:videoId/review` — admins: every track of a video overlaid, history, compare, verdict. */
export function VideoReviewPage() {
  const { videoId = "" } = useParams();
  const id = Number(videoId);
  const qc = useQueryClient();
  const review = useVideoReview(id);
  const [selected, setSelected] = useState<number | null>(null);
  const challenge = useMutation({
    mutationFn: (on: boolean) => refineApi.setChallenging(id, on),
    onSuccess: () => qc.invalidateQueries({ queryKey: ["review", id] }),
  });
  if (review.isPending) return <Spinner label="Loading the tracks" />;
  if (review.isError) return <ErrorNotice error={review.error} />;
  const data = review.data;
  const withPoints = tracksWithRevision(data.tracks);
  const current = selected ?? withPoints[0]?.track_id ?? null;
  return (
    <div className="review-page">
      <div className="page-head">
        <div>
          <p className="breadcrumb">
            <Link to={`/videos/${String(id)}`}>{data.video.name}</Link> / review
          </p>
          <h1>Review tracks of {data.video.name}</h1>
          <p className="muted">
            {withPoints.length} of {data.tracks.length} tracks have a revision · {data.video.width}×{data.video.height}, {data.video.num_frames} frames
          </p>
        </div>
        <label className="field-inline" title="Its refined tracks get a second refinement (phase 3) by a different refiner">
          <input type="checkbox" checked={data.challenging} disabled={challenge.isPending} onChange={(e) => challenge.mutate(e.target.checked)} />
          Challenging video (phase 3)
        </label>
      </div>
      {challenge.isError && <ErrorNotice error={challenge.error} />}
      {challenge.isSuccess && challenge.data.phase3_tasks > 0 && (
        <div className="notice notice-success" role="status">
          {challenge.data.phase3_tasks} tracks queued for phase 3.
        </div>
      )}
      {withPoints.length === 0 ? (
        <div className="notice">No track of this video has a revision yet.</div>
      ) : (
        <ReviewBody key={id} data={data} tracks={withPoints} selected={current} onSelect={setSelected} />
      )}
    </div>
  );
}

function ReviewBody({
  data,
  tracks,
  selected,
  onSelect,
}: {
  data: { video: { id: number; name: string; width: number; height: number; num_frames: number; fps: number } };
  tracks: ReviewTrack[];
  selected: number | null;
  onSelect: (id: number) => void;
}) {
  const { video } = data;
  const T = video.num_frames;
  const controls = useRef<PlayerControls | null>(null);
  const [frame, setFrame] = useState(0);
  const frameRef = useRef(0);
  const [showAll, setShowAll] = useState(true);
  const [help, setHelp] = useState(false);
  const [compare, setCompare] = useState<Compared | null>(null);
  const frameUrl = useCallback((t: number) => mediaUrls.frame(video.id, t), [video.id]);
  const sel = tracks.find((t) => t.track_id === selected) ?? null;

  const drawn = useMemo(() => drawnReviewTracks(tracks), [tracks]);
  useEffect(() => {
    const list = showAll ? [...drawn] : drawn.filter((d) => d.id === selected);
    if (compare && selected !== null) {
      // The older revision of the comparison as a white ghost under the newer one.
      list.unshift(drawnTrack(-1, "#ffffff", compare.points.a));
      const i = list.findIndex((d) => d.id === selected);
      const mine = list[i];
      if (i >= 0 && mine) list[i] = drawnTrack(selected, mine.colour, compare.points.b);
    }
    controls.current?.setTracks(list, selected);
  }, [drawn, selected, showAll, compare]);

  const go = (t: number, direction: 1 | -1 = 1, step = 1) => {
    const next = Math.min(T - 1, Math.max(0, t));
    if (controls.current?.isPlaying) controls.current.pause();
    frameRef.current = next;
    controls.current?.show(next, { direction, step, playing: false });
    setFrame(next);
  };
  useKeymap(
    {
      "video:next-frame": () => go(frameRef.current + 1, 1),
      "video:prev-frame": () => go(frameRef.current - 1, -1),
      "video:forward-5": () => go(frameRef.current + 5, 1, 5),
      "video:back-5": () => go(frameRef.current - 5, -1, 5),
      "video:first-frame": () => go(0),
      "video:last-frame": () => go(T - 1, -1),
      "refine:play": () => {
        const c = controls.current;
        if (c?.isPlaying) c.pause();
        else c?.play(1);
      },
      "refine:zoom-in": () => controls.current?.zoomBy(1.5),
      "refine:zoom-out": () => controls.current?.zoomBy(1 / 1.5),
      "refine:zoom-reset": () => controls.current?.resetZoom(),
      "app:help": () => setHelp((h) => !h),
    },
    !help,
  );
  useKeymap({ "app:help": () => setHelp(false), "app:close": () => setHelp(false) }, help);

  const selPoints = compare?.points.b ?? sel?.points ?? null;
  const rows = useMemo<TimelineRow[]>(() => {
    const list: TimelineRow[] = [
      {
        id: "visibility",
        label: "Visible / hidden",
        height: 14,
        kind: "cells",
        colour: (t) => (selPoints?.[t]?.[2] ? TIMELINE_COLOURS.visible : TIMELINE_COLOURS.hidden),
      },
    ];
    return list;
  }, [selPoints]);
  const [extraRows, setExtraRows] = useState<TimelineRow[]>([]);
  const onCompare = useCallback((c: Compared | null, rowsOf: TimelineRow[]) => {
    setCompare(c);
    setExtraRows(rowsOf);
  }, []);
  const allRows = useMemo(() => [...rows, ...extraRows], [rows, extraRows]);

  return (
    <>
      <div className="review-main">
        <PlayerCanvas
          video={video}
          frameUrl={frameUrl}
          query={sel ? sel.query : null}
          initialFrame={0}
          mode="view"
          controls={controls}
          label={`Frame ${String(frame + 1)} of ${video.name} with its tracks`}
          onDrawn={(t) => {
            if (controls.current?.isPlaying) {
              frameRef.current = t;
              setFrame(t);
            }
          }}
        />
        <aside className="review-side" aria-label="Tracks">
          <div className="refine-counter">
            Frame <strong>{frame + 1}</strong> / {T}
          </div>
          <label className="field-inline small">
            <input type="checkbox" checked={showAll} onChange={(e) => setShowAll(e.target.checked)} />
            All tracks
          </label>
          <ul className="track-list" aria-label="Tracks of this video">
            {tracks.map((t, i) => (
              <li key={t.track_id}>
                <button
                  type="button"
                  className={`track-pick${t.track_id === selected ? " selected" : ""}`}
                  aria-pressed={t.track_id === selected}
                  onClick={() => {
                    setCompare(null);
                    setExtraRows([]);
                    onSelect(t.track_id);
                  }}
                >
                  <i style={{ background: trackColour(i) }} />
                  <span>
                    Track {t.track_id} <span className="muted small">{t.query.kind}</span>
                  </span>
                  <span className={`track-status status-${t.status}`}>{t.status}</span>
                </button>
              </li>
            ))}
          </ul>
          <button type="button" className="button button-quiet small" onClick={() => setHelp(true)}>
            Shortcuts (?)
          </button>
        </aside>
      </div>
      <TimelineCanvas numFrames={T} rows={allRows} cursor={frame} queryFrame={sel?.query.frame ?? null} version={compare?.b ?? 0} onSeek={(t) => go(t, t >= frameRef.current ? 1 : -1)} />
      {sel && (
        <RevisionComparison
          key={sel.track_id}
          track={sel}
          onCompare={onCompare}
          onSeek={(t) => go(t)}
          describe={(r) => `${String(r.id)} · phase ${String(r.phase)} · ${r.author ?? "import / consensus"} · ${formatDateTime(r.created_at)}`}
        />
      )}
      {help && <HelpOverlay onClose={() => setHelp(false)} namespaces={["video", "app"]} />}
    </>
  );
}
