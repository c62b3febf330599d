import { startTransition, useCallback, useEffect, useMemo, useRef, useState } from "react";
import { useNavigate } from "react-router";
import { mediaUrls } from "../../api/endpoints";
import { errorMessage } from "../../api/errors";
import { refineApi, type AssistMode, type RefineAssignment } from "../../api/refineApi";
import { afterPaintLatest } from "../../canvas/afterPaint";
import { trackColour } from "../../canvas/trackDraw";
import { HelpOverlay } from "../../components/HelpOverlay";
import { PlayerCanvas, type PlayerControls } from "../../components/PlayerCanvas";
import { ReferenceCanvas } from "../../components/ReferenceCanvas";
import { TimelineCanvas } from "../../components/TimelineCanvas";
import { useKeymap } from "../../hooks/useKeymap";
import { describeAction, type Handlers } from "../../keymap";
import { statusText } from "../../phase1/sender";
import { ensureSession } from "../../phase1/session";
import { assistSummary, nextToCheck, planAssist, provenanceBadge, spanProposals } from "../../refine/assist";
import type { Draft } from "../../refine/draft";
import { TIMELINE_COLOURS, playerRows, spreadColour } from "../../refine/timelineRows";
import type { Refusal } from "../../refine/trackEditor";
import { useRefineSession } from "../../refine/useRefineSession";
import { AssistTools } from "./AssistTools";
import { ConflictDialog } from "./ConflictDialog";

const ZOOM_STEP = 1.5;
/** The page around the frame re-renders at most this often while the frame moves (afterPaintLatest). */
const PAGE_GAP_MS = 100;
const REFUSALS: Record<Refusal, string> = {
  "query-frame": "This is the query frame: its point defines the track and stays where it is.",
  outside: "That is outside the frame.",
  hidden: "The point is hidden in this frame: press H to show it, or click where it is.",
  unchanged: "",
  "not-proposed": "Nothing to confirm here: no unconfirmed assist proposal.",
};

export function RefineWorkbench({
  assignment,
  draft,
  offline,
  restored,
}: {
  assignment: RefineAssignment;
  draft: Draft;
  offline: boolean;
  restored: boolean;
}) {
  const navigate = useNavigate();
  const { session, status, conflict, leaseLost } = useRefineSession(assignment, draft);
  const { editor, viewed } = session;
  const { video, query } = assignment;
  const T = video.num_frames;
  const controls = useRef<PlayerControls | null>(null);
  const [frame, setFrame] = useState(() => (query.frame >= 0 && query.frame < T ? query.frame : 0));
  const frameRef = useRef(frame);
  const [shown, setShown] = useState<number | null>(null);
  const [playing, setPlaying] = useState(false);
  const [loading, setLoading] = useState(false);
  const [zoom, setZoom] = useState(1);
  const [pointLoupe, setPointLoupe] = useState(false);
  const [help, setHelp] = useState(false);
  const [hint, setHint] = useState<string>(restored ? "Your unsaved edits from before were restored." : "");
  const [version, setVersion] = useState(0);
  const [submitted, setSubmitted] = useState(assignment.submitted);
  const [submitError, setSubmitError] = useState<string | null>(null);
  const [submitting, setSubmitting] = useState(false);
  const readOnly = submitted || leaseLost !== null;
  const assistEnabled = assignment.queue.assist_enabled === true;
  const [assistMode, setAssistMode] = useState<AssistMode>("flow");
  const [assisting, setAssisting] = useState(false);
  const frameUrl = useCallback((t: number) => mediaUrls.frame(video.id, t), [video.id]);

  // The track drawn is the editor's own arrays: an edit is one redraw, no copies.
  useEffect(() => {
    const { xs, ys, vis, provenance } = editor.arrays;
    controls.current?.setTracks([{ id: assignment.track_id, colour: trackColour(0), xs, ys, vis, provenance }], assignment.track_id);
  }, [editor, assignment.track_id]);

  // The page around the frame (counter, timeline cursor, readouts) follows the frame after it is
  // painted, at most every PAGE_GAP_MS: while a key is held it re-renders 10 times a second, not
  // 30, leaving the cores to the frames (the picture itself moves at every repeat).
  const frameAfterPaint = useMemo(
    () =>
      afterPaintLatest((t: number) => {
        startTransition(() => {
          setFrame(t);
        });
      }, PAGE_GAP_MS),
    [],
  );
  const go = useCallback(
    (t: number, motion?: { direction: 1 | -1; step: number }) => {
      const c = controls.current;
      const next = Math.min(T - 1, Math.max(0, t));
      if (c?.isPlaying) c.pause();
      frameRef.current = next;
      // The frame is painted here, in the key's own task; the page around it (counter,
      // timeline cursor) follows once the browser has shown the frame, as a transition.
      c?.show(next, motion ? { ...motion, playing: false } : undefined);
      frameAfterPaint(next);
    },
    [T, frameAfterPaint],
  );
  const step = (delta: number) => {
    go(frameRef.current + delta, { direction: delta < 0 ? -1 : 1, step: Math.abs(delta) });
  };

  const afterEdit = (result: { edit: unknown; refused?: Refusal }) => {
    if (result.edit) {
      session.changed();
      controls.current?.redraw();
      controls.current?.followPoint();
      setVersion((v) => v + 1);
      setHint("");
    } else if (result.refused && REFUSALS[result.refused]) {
      setHint(REFUSALS[result.refused]);
    }
  };
  const edit = (fn: (t: number) => { edit: unknown; refused?: Refusal }) => {
    if (readOnly) return;
    const t = frameRef.current;
    if (controls.current?.shownFrame !== t) {
      setHint("Wait for the frame to load before editing it.");
      return;
    }
    afterEdit(fn(t));
  };
  const undoRedo = (which: "undo" | "redo") => {
    if (readOnly) return;
    const e = which === "undo" ? editor.undo() : editor.redo();
    if (!e) {
      setHint(which === "undo" ? "Nothing to undo." : "Nothing to redo.");
      return;
    }
    const t = e.changes[0]?.t;
    if (t !== undefined && t !== frameRef.current) go(t);
    afterEdit({ edit: e });
  };
  const nudge = (dx: number, dy: number) => {
    edit((t) => editor.nudge(t, dx, dy));
  };
  const togglePlay = () => {
    const c = controls.current;
    if (!c) return;
    if (c.isPlaying) c.pause();
    else c.play(1);
  };
  const toggleLoupe = () => {
    setPointLoupe((on) => {
      controls.current?.setLoupe(on ? "pointer" : "point", true);
      return !on;
    });
  };

  const assist = async () => {
    if (readOnly || assisting) return;
    if (!assistEnabled) {
      setHint("Assist is not enabled for this queue: an admin can enable it on the queue's page.");
      return;
    }
    const plan = planAssist(editor, frameRef.current, assistMode);
    if ("refused" in plan) {
      setHint(plan.refused);
      return;
    }
    const { start, end } = plan.body;
    const before = editor.version;
    setAssisting(true);
    setHint(`Assist is working on frames ${String(start + 1)}–${String(end + 1)}…`);
    try {
      await ensureSession();
      const answer = await refineApi.assist(assignment.id, plan.body);
      if (editor.version !== before) {
        setHint("The track changed while assist was working: press F again.");
        return;
      }
      afterEdit(editor.applyProposals(`Assist frames ${String(start + 1)}–${String(end + 1)}`, answer.frames));
      setHint(assistSummary(answer));
    } catch (err) {
      setHint(errorMessage(err));
    } finally {
      setAssisting(false);
    }
  };
  const confirmHere = () => edit((t) => editor.confirm([t]));
  const confirmSpan = () => edit((t) => editor.confirm(spanProposals(editor, t)));
  const toCheck = (dir: 1 | -1) => {
    const t = nextToCheck(editor.arrays.provenance, frameRef.current, dir);
    if (t === null) setHint(dir === 1 ? "No proposal or unfilled frame after this one." : "No proposal or unfilled frame before this one.");
    else go(t, { direction: dir, step: 1 });
  };

  const handlers: Handlers = {
    "video:next-frame": () => step(1),
    "video:prev-frame": () => step(-1),
    "video:forward-5": () => step(5),
    "video:back-5": () => step(-5),
    "video:first-frame": () => go(0, { direction: 1, step: 1 }),
    "video:last-frame": () => go(T - 1, { direction: -1, step: 1 }),
    "refine:play": togglePlay,
    "refine:nudge-left": () => nudge(-1, 0),
    "refine:nudge-right": () => nudge(1, 0),
    "refine:nudge-up": () => nudge(0, -1),
    "refine:nudge-down": () => nudge(0, 1),
    "refine:nudge-left-5": () => nudge(-5, 0),
    "refine:nudge-right-5": () => nudge(5, 0),
    "refine:nudge-up-5": () => nudge(0, -5),
    "refine:nudge-down-5": () => nudge(0, 5),
    "refine:toggle-hidden": () => edit((t) => editor.toggleVisible(t)),
    "refine:assist": () => void assist(),
    "refine:confirm": confirmHere,
    "refine:confirm-span": confirmSpan,
    "refine:next-check": () => toCheck(1),
    "refine:prev-check": () => toCheck(-1),
    "refine:undo": () => undoRedo("undo"),
    "refine:redo": () => undoRedo("redo"),
    "refine:loupe": toggleLoupe,
    "refine:zoom-in": () => controls.current?.zoomBy(ZOOM_STEP),
    "refine:zoom-out": () => controls.current?.zoomBy(1 / ZOOM_STEP),
    "refine:zoom-reset": () => controls.current?.resetZoom(),
    "app:help": () => setHelp((h) => !h),
  };
  useKeymap(handlers, !help && !conflict);
  useKeymap({ "app:help": () => setHelp(false), "app:close": () => setHelp(false) }, help);

  const shownAfterPaint = useMemo(
    () =>
      afterPaintLatest(({ t, playing }: { t: number; playing: boolean }) => {
        startTransition(() => {
          setShown(t);
          if (playing) setFrame(t);
        });
      }, PAGE_GAP_MS),
    [],
  );
  const onDrawn = useCallback(
    (t: number) => {
      session.markViewed(t);
      const playing = controls.current?.isPlaying ?? false;
      if (playing) frameRef.current = t;
      shownAfterPaint({ t, playing });
    },
    [session, shownAfterPaint],
  );

  const seek = (t: number) => {
    go(t, { direction: t >= frameRef.current ? 1 : -1, step: 1 });
  };

  const spread = assignment.phase1_spread;
  const answers = assignment.phase1_answers;
  const rows = useMemo(() => playerRows(editor, viewed, { spread, answers }, { assist: assistEnabled }), [editor, viewed, spread, answers, assistEnabled]);
  const lists = editor.provenanceWire();
  const counts = { unconfirmed: lists.machine_frames.length, notFilled: lists.not_filled.length, confirmed: lists.confirmed_frames.length };
  const badge = shown !== null ? provenanceBadge(editor.provenance(shown)) : null;

  const point = shown !== null ? editor.point(shown) : null;
  const allViewed = viewed.complete;

  const submit = async () => {
    setSubmitError(null);
    setSubmitting(true);
    try {
      await session.autosave.sender.flush(true);
      if (session.autosave.hasUnsaved || session.autosave.conflict) {
        setSubmitError("Your last changes are not saved yet; try again once the status says Saved.");
        return;
      }
      await refineApi.submit(assignment.id, session.autosave.draft.parentId, viewed.ranges());
      setSubmitted(true);
    } catch (err) {
      setSubmitError(errorMessage(err));
    } finally {
      setSubmitting(false);
    }
  };

  const nextTrack = async () => {
    try {
      const next = await refineApi.next(Number(assignment.queue.id));
      if (next) void navigate(`/refine/a/${String(next.id)}`);
      else void navigate("/refine");
    } catch (err) {
      setSubmitError(errorMessage(err));
    }
  };

  const statusLine = conflict ? "Conflict: not saved" : statusText(status);
  return (
    <div className="refine-workbench" data-version={version}>
      <div className="refine-bar">
        <div className="refine-title">
          <strong>Track {assignment.track_id}</strong>
          <span className="muted small">
            {video.name} · phase {assignment.phase} · query {query.kind} at frame {query.frame + 1}
          </span>
        </div>
        <div className="refine-counter" aria-live="polite">
          Frame <strong data-testid="frame-number">{frame + 1}</strong> / {T}
          {loading && <span className="muted small"> · loading…</span>}
        </div>
        <div className={`save-status save-${conflict ? "error" : status.state}`} role="status" data-testid="save-status">
          {statusLine}
          {offline && status.state !== "saved" ? " (started offline)" : ""}
        </div>
        <div className="refine-submit">
          {/* Beside the button it explains: on screen at every size (the side panel scrolls). */}
          <span className="small muted" data-testid="viewed-count">
            Viewed {viewed.size} of {T} frames{allViewed && !submitted ? " — ready to submit" : ""}
          </span>
          {submitted ? (
            <>
              <span className="submitted-badge">Submitted</span>
              <button type="button" className="button button-primary" onClick={() => void nextTrack()}>
                Next track
              </button>
            </>
          ) : (
            <button
              type="button"
              className="button button-primary"
              disabled={readOnly || submitting || !allViewed}
              title={allViewed ? "Hand the track in (read-only afterwards)" : `View every frame first: ${String(T - viewed.size)} not viewed yet`}
              onClick={() => void submit()}
            >
              Submit track
            </button>
          )}
        </div>
      </div>
      {assignment.review && !submitted && (
        <div className="notice notice-error review-note" role="note">
          Returned by {assignment.review.reviewer ?? "a reviewer"}: “{assignment.review.comment}”
        </div>
      )}
      {leaseLost && <div className="notice notice-error">{leaseLost} Your edits are kept in this browser.</div>}
      {submitError && <div className="notice notice-error" role="alert">{submitError}</div>}
      <div className="refine-main">
        <PlayerCanvas
          video={video}
          frameUrl={frameUrl}
          query={query}
          initialFrame={frame}
          mode={readOnly ? "view" : "edit"}
          controls={controls}
          label={`Frame ${String(frame + 1)} of track ${String(assignment.track_id)}: click to put the point`}
          onDrawn={onDrawn}
          onPlace={(t, p) => {
            if (readOnly || t !== frameRef.current) return;
            afterEdit(editor.place(t, p.x, p.y));
          }}
          onLoadingChange={setLoading}
          onPlayingChange={setPlaying}
          onZoom={setZoom}
        >
          {shown !== null && shown === query.frame && <span className="stage-badge">Query frame</span>}
          {badge && (
            <span className={badge.className} data-testid="provenance-badge">
              {badge.text}
            </span>
          )}
        </PlayerCanvas>
        <aside className="refine-side" aria-label="Tools">
          <div className="tool-group">
            <button type="button" className="button icon" onClick={() => step(-5)} title={describeAction("video:back-5")} aria-label="5 frames back">
              «
            </button>
            <button type="button" className="button icon" onClick={() => step(-1)} title={describeAction("video:prev-frame")} aria-label="Previous frame">
              ‹
            </button>
            <button type="button" className="button" onClick={togglePlay} title={describeAction("refine:play")}>
              {playing ? "Pause" : "Play"}
            </button>
            <button type="button" className="button icon" onClick={() => step(1)} title={describeAction("video:next-frame")} aria-label="Next frame">
              ›
            </button>
            <button type="button" className="button icon" onClick={() => step(5)} title={describeAction("video:forward-5")} aria-label="5 frames forward">
              »
            </button>
          </div>
          <div className="point-readout" data-testid="point-readout">
            {point ? (
              <>
                <span className={point.visible ? "pill pill-visible" : "pill pill-hidden"}>{point.visible ? "Visible" : "Hidden"}</span>
                <span className="mono">
                  x {point.x.toFixed(2)} · y {point.y.toFixed(2)}
                </span>
              </>
            ) : (
              <span className="muted">—</span>
            )}
          </div>
          <div className="tool-group">
            <button type="button" className="button" disabled={readOnly} onClick={() => edit((t) => editor.toggleVisible(t))} title={describeAction("refine:toggle-hidden")}>
              {point?.visible === false ? "Mark visible" : "Mark hidden"}
            </button>
          </div>
          {(assistEnabled || counts.unconfirmed + counts.notFilled + counts.confirmed > 0) && (
            <AssistTools
              readOnly={readOnly}
              enabled={assistEnabled}
              busy={assisting}
              mode={assistMode}
              onMode={setAssistMode}
              onAssist={() => void assist()}
              onConfirm={confirmHere}
              onConfirmSpan={confirmSpan}
              onNext={() => toCheck(1)}
              counts={counts}
            />
          )}
          <div className="tool-group">
            <button type="button" className="button" disabled={readOnly || !editor.history.canUndo} onClick={() => undoRedo("undo")} title={describeAction("refine:undo")}>
              Undo
            </button>
            <button type="button" className="button" disabled={readOnly || !editor.history.canRedo} onClick={() => undoRedo("redo")} title={describeAction("refine:redo")}>
              Redo
            </button>
          </div>
          <div className="tool-group">
            <button type="button" className="button icon" onClick={() => controls.current?.zoomBy(1 / ZOOM_STEP)} title={describeAction("refine:zoom-out")} aria-label="Zoom out">
              −
            </button>
            <span className="zoom-level" data-testid="zoom-level">
              {zoom.toFixed(1)}×
            </span>
            <button type="button" className="button icon" onClick={() => controls.current?.zoomBy(ZOOM_STEP)} title={describeAction("refine:zoom-in")} aria-label="Zoom in">
              +
            </button>
            <button type="button" className="button" onClick={() => controls.current?.resetZoom()} title={describeAction("refine:zoom-reset")}>
              Fit
            </button>
          </div>
          <div className="tool-group">
            <button type="button" className="button" aria-pressed={pointLoupe} onClick={toggleLoupe} title={describeAction("refine:loupe")}>
              Loupe on point
            </button>
            <button type="button" className="button button-quiet" onClick={() => setHelp(true)} title={describeAction("app:help")}>
              Shortcuts (?)
            </button>
          </div>
          {hint && (
            <p className="hint small" role="status">
              {hint}
            </p>
          )}
        </aside>
      </div>
      <TimelineCanvas numFrames={T} rows={rows} cursor={frame} queryFrame={query.frame} version={editor.version * 100003 + viewed.size} onSeek={(t) => seek(t)} />
      <div className="refine-foot">
        <ReferenceCanvas
          video={video}
          query={query}
          frameUrl={frameUrl}
          zoom={zoom}
          caption={
            <>
              Reference: frame {query.frame + 1}, the query point
            </>
          }
        />
        <div className="legend small">
          <span><i style={{ background: TIMELINE_COLOURS.visible }} /> visible</span>
          <span><i style={{ background: TIMELINE_COLOURS.hidden }} /> hidden</span>
          {answers && <span><i style={{ background: TIMELINE_COLOURS.notLabelled }} /> not labelled in phase 1</span>}
          <span><i style={{ background: TIMELINE_COLOURS.edited }} /> edited now</span>
          {rows.some((r) => r.id === "assist") && (
            <>
              <span><i className="hatched" style={{ background: TIMELINE_COLOURS.proposed }} /> proposed by assist (unconfirmed)</span>
              <span><i style={{ background: TIMELINE_COLOURS.confirmed }} /> confirmed proposal</span>
              <span><i className="hatched" style={{ background: TIMELINE_COLOURS.notFilled }} /> not filled by assist</span>
            </>
          )}
          <span><i style={{ background: TIMELINE_COLOURS.notViewed }} /> not viewed yet</span>
          {spread && <span><i style={{ background: spreadColour(25) ?? "" }} /> workers disagreed (spread of clicks)</span>}
        </div>
      </div>
      {help && <HelpOverlay onClose={() => setHelp(false)} namespaces={["video", "refine", "app"]} />}
      {conflict && (
        <ConflictDialog
          conflict={conflict}
          onKeepMine={(headId) => {
            session.autosave.keepMine(headId);
          }}
          onTakeTheirs={async () => {
            const fresh = await refineApi.get(assignment.id);
            editor.reset(fresh.points, fresh);
            session.autosave.takeTheirs(fresh.head_revision_id, fresh.points, editor.provenanceWire());
            controls.current?.redraw();
            setVersion((v) => v + 1);
          }}
        />
      )}
    </div>
  );
}
