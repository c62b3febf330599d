import { useCallback, useMemo, useRef, useState } from "react";
import { Link, useNavigate, useParams, useSearchParams } from "react-router";
import { useDeleteVideo, useRenameVideo } from "../api/datasetQueries";
import { useVideo } from "../api/queries";
import type { Video } from "../api/types";
import { clampFrameIndex } from "../canvas/geometry";
import { ErrorNotice } from "../components/ErrorNotice";
import { FrameCanvas, type StageControls } from "../components/FrameCanvas";
import { HelpOverlay } from "../components/HelpOverlay";
import { DeleteControl, RenameControl } from "../components/ManageControls";
import { Spinner } from "../components/Spinner";
import { frameCounter, videoSummary } from "../format";
import { useCurrentSession } from "../hooks/useCurrentSession";
import { useKeymap } from "../hooks/useKeymap";
import { drawnReviewTracks, tracksWithRevision, useVideoReview } from "../hooks/useVideoTracks";
import { FrameControls } from "./video/FrameControls";
import { LegendBar } from "./video/QueryLegend";
import { QueryPanel } from "./video/QueryPanel";
import { QueryWorkbench } from "./video/QueryWorkbench";
import { TrackLegend } from "./video/TrackLegend";
import { useQueryTools } from "./video/useQueryTools";

export function VideoPage() {
  const { videoId = "" } = useParams();
  const video = useVideo(videoId);
  if (video.isPending) return <Spinner label="Loading video" />;
  if (video.isError) return <ErrorNotice error={video.error} />;
  return <VideoViewer key={String(video.data.id)} video={video.data} />;
}

function VideoViewer({ video }: { video: Video }) {
  const [params] = useSearchParams();
  const last = Math.max(0, video.num_frames - 1);
  // `?t=` opens the video at a given frame index; the index is the only frame key.
  const [frame, setFrame] = useState(() => clampFrameIndex(Number(params.get("t") ?? 0), video.num_frames));
  const [drawn, setDrawn] = useState<number | null>(null);
  const [loading, setLoading] = useState(false);
  const [loadError, setLoadError] = useState<string | null>(null);
  const [help, setHelp] = useState(false);
  // The admin's query tools (masks, sampling, editing) over the same canvas.
  const admin = useCurrentSession().user.role === "admin";
  const tools = useQueryTools(video, drawn, admin);
  // Every track with a revision, drawn as on the review page (the review listing is admin-only).
  const review = useVideoReview(Number(video.id), admin);
  const tracks = useMemo(() => tracksWithRevision(review.data?.tracks ?? []), [review.data]);
  const drawnTracks = useMemo(() => drawnReviewTracks(tracks), [tracks]);
  const [tracksShown, setTracksShown] = useState(true);
  const stage = useRef<StageControls | null>(null);
  const [zoom, setZoom] = useState(1);
  const zoomBy = useCallback((how: "in" | "out" | "reset") => {
    if (how === "reset") stage.current?.resetZoom();
    else stage.current?.zoomBy(how === "in" ? 1.5 : 1 / 1.5);
  }, []);

  const go = useCallback((t: number) => setFrame(clampFrameIndex(t, video.num_frames)), [video.num_frames]);
  const step = useCallback((d: number) => setFrame((f) => clampFrameIndex(f + d, video.num_frames)), [video.num_frames]);

  useKeymap(
    help
      ? { "app:help": () => setHelp(false), "app:close": () => setHelp(false) }
      : {
          "video:next-frame": () => step(1),
          "video:prev-frame": () => step(-1),
          "video:forward-5": () => step(5),
          "video:back-5": () => step(-5),
          "video:first-frame": () => go(0),
          "video:last-frame": () => go(last),
          ...tools.handlers,
          "zoom:in": () => zoomBy("in"),
          "zoom:out": () => zoomBy("out"),
          "zoom:reset": () => zoomBy("reset"),
          "zoom:loupe": () => stage.current?.toggleLoupe(),
          ...(admin ? { "queries:tracks": () => setTracksShown((v) => !v) } : {}),
          "app:help": () => setHelp(true),
        },
  );

  const onDrawn = useCallback((t: number) => {
    setDrawn(t);
    setLoadError(null);
  }, []);
  const onError = useCallback((t: number) => setLoadError(`Frame ${t} could not be loaded.`), []);

  return (
    <div className="video-page">
      <div className="video-head">
        <div>
          <nav className="breadcrumb" aria-label="Breadcrumb">
            <Link to="/">Datasets</Link> <span aria-hidden="true">/</span>
          </nav>
          <h1>{video.name}</h1>
          <p className="muted small">{videoSummary(video)}</p>
        </div>
        <div className="page-actions">
          <Link className="button" to={`/videos/${String(video.id)}/review`}>
            Review tracks
          </Link>
          {tools.enabled && <ManageVideo video={video} />}
          <button type="button" className="button button-quiet" onClick={() => setHelp(true)} title="Keyboard shortcuts (?)">
            Shortcuts <kbd>?</kbd>
          </button>
        </div>
      </div>

      <div className={tools.enabled ? "video-workspace" : "video-main"}>
        <div className="video-main">
          <div className="stage" aria-busy={loading}>
            <FrameCanvas
              video={video}
              frame={frame}
              onDrawn={onDrawn}
              onLoadingChange={setLoading}
              onError={onError}
              annotations={tools.annotations}
              tracks={drawnTracks}
              tracksShown={tracksShown}
              controls={stage}
              onZoom={setZoom}
            />
            {loading && <div className="stage-badge">Loading frame {frame}…</div>}
            {loadError && (
              <div className="stage-badge stage-badge-error" role="alert">
                {loadError}
              </div>
            )}
          </div>
          {tools.enabled && <LegendBar objects={tools.objects} masksShown={tools.layers.masks} />}
          {admin && <TrackLegend tracks={tracks} shown={tracksShown} onShown={setTracksShown} zoom={zoom} onZoom={zoomBy} />}

          <FrameControls
            frame={frame}
            numFrames={video.num_frames}
            counter={frameCounter(frame, video.num_frames)}
            drawn={drawn}
            onGo={go}
            onStep={step}
          />
        </div>
        {tools.enabled && <QueryPanel tools={tools} onGo={go} />}
      </div>
      {tools.enabled && <QueryWorkbench tools={tools} onGo={go} />}

      {help && (
        <HelpOverlay onClose={() => setHelp(false)} namespaces={tools.enabled ? ["video", "queries", "zoom", "app"] : ["video", "zoom", "app"]} />
      )}
    </div>
  );
}

function ManageVideo({ video }: { video: Video }) {
  const rename = useRenameVideo(video);
  const remove = useDeleteVideo(video);
  const navigate = useNavigate();
  return (
    <>
      <RenameControl
        what="video"
        name={video.name}
        pending={rename.isPending}
        error={rename.error}
        onReset={rename.reset}
        onRename={(name, done) => rename.mutate(name, { onSuccess: done })}
      />
      <DeleteControl
        what="video"
        consequence={`“${video.name}” with its ${String(video.num_frames)} frames, queries and labels`}
        pending={remove.isPending}
        error={remove.error}
        onDelete={(force) =>
          remove.mutate(force, { onSuccess: () => void navigate(`/datasets/${String(video.dataset_id)}`, { replace: true }) })
        }
      />
    </>
  );
}
