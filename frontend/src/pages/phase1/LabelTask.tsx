import { useCallback, useEffect, useMemo, useRef, useState } from "react";
import { mediaUrls } from "../../api/endpoints";
import { errorMessage } from "../../api/errors";
import { phase1Api, type Assignment, type SubmitOut } from "../../api/phase1Api";
import type { Point } from "../../canvas/geometry";
import { HelpOverlay } from "../../components/HelpOverlay";
import { PairCanvas, type PairControls } from "../../components/PairCanvas";
import { describeAction } from "../../keymap";
import {
  canGoNext,
  clampPosition,
  firstUnanswered,
  mergeAnswers,
  positionLabel,
  progressOf,
  resumePosition,
  submitBlocker,
  taskScope,
  type LocalAnswer,
  type whichPoint,
} from "../../phase1/labelling";
import { instructionsSeen, markInstructionsSeen } from "../../phase1/memory";
import { warmFrames } from "../../phase1/offlineFrames";
import { framePainted, markAnswer } from "../../phase1/perf";
import { useHeartbeat } from "../../phase1/useHeartbeat";
import { phase1Keymap, usePhase1Keys } from "../../phase1/usePhase1Keys";
import { useSaver } from "../../phase1/useSaver";
import { ensureSession } from "../../phase1/session";
import { Instructions } from "./Instructions";
import { ProgressStrip } from "./ProgressStrip";
import { SaveIndicator } from "./SaveIndicator";

const ZOOM_STEP = 1.5;
const FIRST_TASK = { task: 1, change: "first" } as const;
/** Frames of the segment fetched ahead for offline use. */
const WARM_FRAMES = 400;

/** Buttons that must not keep the focus after a mouse click (Enter then means "Next"). */
const noFocusOnPointer = (e: React.PointerEvent) => {
  e.preventDefault();
};

export function LabelTask({
  assignment,
  point = FIRST_TASK,
  onSubmitted,
  onAnswersChange,
}: {
  assignment: Assignment;
  /** Which task of the worker's on this page this is, and whether its point is new to them. */
  point?: ReturnType<typeof whichPoint>;
  onSubmitted: (result: SubmitOut) => void;
  /** Every change of the answers (the page keeps a snapshot for an offline reload). */
  onAnswersChange?: (answers: ReadonlyMap<number, LocalAnswer>) => void;
}) {
  const { frames, video, query } = assignment;
  const [leaseLost, setLeaseLost] = useState(false);
  const { saver, status } = useSaver(assignment.id, () => setLeaseLost(true));
  const [initial] = useState(() => {
    const a = mergeAnswers(frames, assignment.answers, saver.outbox.pending);
    return { answers: a, pos: resumePosition(frames, a) };
  });
  const [answers, setAnswers] = useState<Map<number, LocalAnswer>>(initial.answers);
  const [pos, setPos] = useState(initial.pos);
  const [hint, setHint] = useState<string | null>(null);
  const [help, setHelp] = useState(false);
  const [instructionsOpen, setInstructionsOpen] = useState(() => !instructionsSeen());
  const [zoom, setZoom] = useState(1);
  const [loupe, setLoupe] = useState(true);
  const [loadError, setLoadError] = useState<string | null>(null);
  const [submitting, setSubmitting] = useState(false);
  const [submitError, setSubmitError] = useState<string | null>(null);
  const controls = useRef<PairControls | null>(null);
  const submitRef = useRef<HTMLButtonElement>(null);
  const shownAt = useRef(0);

  const frame = frames[pos] ?? frames[0] ?? 0;
  const answer = answers.get(frame) ?? null;
  const progress = progressOf(frames, answers);
  const firstOpen = firstUnanswered(frames, answers);
  const upcoming = useMemo(() => frames.slice(pos + 1, pos + 3), [frames, pos]);
  const atEnd = pos === frames.length - 1;
  const blocker = submitBlocker(frames, answers, status.pending);

  useEffect(() => {
    onAnswersChange?.(answers);
  }, [answers, onAnswersChange]);

  // The rest of the segment (and the reference) goes into the frame cache in the background,
  // so that the worker can go on without a network. Started once per assignment.
  const [warmFrom] = useState(initial.pos);
  useEffect(() => {
    const controller = new AbortController();
    const urls = [query.frame, ...frames.slice(warmFrom, warmFrom + WARM_FRAMES)].map((t) => mediaUrls.frame(video.id, t));
    const timer = window.setTimeout(() => void warmFrames(urls, controller.signal), 800);
    return () => {
      window.clearTimeout(timer);
      controller.abort();
    };
  }, [frames, query.frame, video.id, warmFrom]);

  useHeartbeat(assignment.id, assignment.lease_seconds, !leaseLost, () => setLeaseLost(true));

  const answerFrame = useCallback(
    (f: number, a: LocalAnswer) => {
      setAnswers((prev) => new Map(prev).set(f, a));
      const duration = shownAt.current > 0 ? Math.round(performance.now() - shownAt.current) : null;
      saver.sender.enqueue({ frame: f, ...a, duration_ms: duration });
      setHint(null);
      setSubmitError(null);
    },
    [saver],
  );

  const goTo = useCallback(
    (p: number) => {
      setPos(clampPosition(p, frames));
      setHint(null);
    },
    [frames],
  );

  // At the end the Submit button takes the focus (Enter then submits), once it is enabled.
  const [endReached, setEndReached] = useState(0);
  useEffect(() => {
    if (endReached > 0) submitRef.current?.focus();
  }, [endReached]);
  const reachEnd = () => {
    setHint(null);
    setEndReached((n) => n + 1);
  };

  const next = (timeStamp: number) => {
    if (!answers.has(frame)) {
      setHint("Click on the point first — or press Hidden if you cannot see it.");
      return;
    }
    if (canGoNext(pos, frames, answers)) {
      markAnswer(timeStamp, "next");
      goTo(pos + 1);
    } else if (atEnd) reachEnd();
  };

  const hidden = (timeStamp: number) => {
    answerFrame(frame, { visible: false, x: null, y: null });
    if (!atEnd) {
      markAnswer(timeStamp, "hidden");
      goTo(pos + 1);
    } else reachEnd();
  };

  const onPlace = useCallback(
    (f: number, p: Point) => {
      if (f !== frame) return;
      answerFrame(f, { visible: true, x: p.x, y: p.y });
    },
    [frame, answerFrame],
  );

  const onDrawn = useCallback(
    (f: number) => {
      shownAt.current = performance.now();
      setLoadError(null);
      framePainted(f);
    },
    [],
  );

  const zoomBy = (factor: number) => controls.current?.zoomBy(factor);
  const toggleLoupe = () => {
    setLoupe((on) => {
      controls.current?.setLoupe(!on);
      return !on;
    });
  };

  usePhase1Keys(
    help
      ? { "app:help": () => setHelp(false), "app:close": () => setHelp(false) }
      : {
          "phase1:next": (e) => next(e.timeStamp),
          "phase1:prev": () => goTo(pos - 1),
          "phase1:hidden": (e) => hidden(e.timeStamp),
          "phase1:zoom-in": () => zoomBy(ZOOM_STEP),
          "phase1:zoom-out": () => zoomBy(1 / ZOOM_STEP),
          "phase1:zoom-reset": () => controls.current?.resetZoom(),
          "phase1:loupe": toggleLoupe,
          "app:help": () => setHelp(true),
        },
  );

  const submit = async () => {
    if (firstOpen >= 0) {
      goTo(firstOpen);
      setHint("This frame still needs an answer.");
      return;
    }
    setSubmitting(true);
    setSubmitError(null);
    try {
      await saver.sender.flush();
      if (!saver.outbox.isEmpty) {
        throw new Error(
          navigator.onLine
            ? "Some answers are not saved yet. Please wait a moment and submit again."
            : "You are offline. Your answers are kept on this computer; submit again when you are back online.",
        );
      }
      await ensureSession();
      const result = await phase1Api.submit(assignment.id);
      saver.outbox.clear();
      onSubmitted(result);
    } catch (err) {
      setSubmitError(errorMessage(err));
    } finally {
      setSubmitting(false);
    }
  };

  const closeInstructions = useCallback(() => {
    setInstructionsOpen((open) => {
      if (open) markInstructionsSeen();
      return !open;
    });
  }, []);

  const badge = answer ? (
    answer.visible ? (
      <div className="answer-badge answer-badge-placed">Point placed — click again to move it</div>
    ) : (
      <div className="answer-badge answer-badge-hidden">Marked hidden</div>
    )
  ) : (
    <div className="answer-badge">Click the point, or press Hidden</div>
  );

  return (
    <div className="label-task">
      <div className="task-head">
        <div className="task-head-left">
          <h1 className="task-title">
            {point.change === "new" && (
              <span className="new-point-badge" data-testid="new-point">
                New point · task {point.task}
              </span>
            )}
            {point.change === "same" && (
              <span className="new-point-badge same-point-badge" data-testid="same-point">
                Same point, more frames
              </span>
            )}{" "}
            Find the point in every frame
          </h1>
          <p className="muted small task-scope">
            {point.change === "new" && (
              <strong className="new-point-text" role="status">
                A different point from your last task: look at the yellow arrow in the reference first.{" "}
              </strong>
            )}
            {taskScope(assignment)}
          </p>
        </div>
        <div className="task-head-right">
          <SaveIndicator status={status} />
          <button
            type="button"
            className="button button-quiet"
            onPointerDown={noFocusOnPointer}
            onClick={() => setHelp(true)}
            title="Keyboard shortcuts (?)"
          >
            Shortcuts <kbd>?</kbd>
          </button>
        </div>
      </div>

      {leaseLost && (
        <div className="notice notice-error" role="alert">
          Your time for this part ran out and it may have been given to someone else. Your answers are saved; you can
          still try to submit.
        </div>
      )}

      <Instructions open={instructionsOpen} onToggle={closeInstructions} hasBox={query.bbox !== null} />

      <PairCanvas
        video={video}
        query={query}
        frame={frame}
        answer={answer}
        upcoming={upcoming}
        mode="label"
        controls={controls}
        referenceCaption={
          <>
            <strong>Reference</strong> <span className="muted">— the point to find</span>
          </>
        }
        currentCaption={
          <>
            <strong className="frame-position">{positionLabel(pos, frames.length)}</strong>{" "}
            <span className="muted">(video frame {frame})</span>
          </>
        }
        currentBadge={
          <>
            {badge}
            {loadError && (
              <div className="answer-badge answer-badge-error" role="alert">
                {loadError}{" "}
                <button type="button" className="link-button" onClick={() => controls.current?.retry()}>
                  Retry
                </button>
              </div>
            )}
          </>
        }
        onPlace={onPlace}
        onDrawn={onDrawn}
        onError={(f) => setLoadError(`Frame ${String(f)} could not be loaded.`)}
        onZoom={setZoom}
      />

      <div className="label-bar card">
        <button
          type="button"
          className="button button-big"
          onPointerDown={noFocusOnPointer}
          onClick={() => goTo(pos - 1)}
          disabled={pos === 0}
          title={describeAction("phase1:prev")}
        >
          ← Back
        </button>
        <button
          type="button"
          className={`button button-big button-hidden${answer && !answer.visible ? " is-active" : ""}`}
          onPointerDown={noFocusOnPointer}
          onClick={(e) => hidden(e.timeStamp)}
          title={describeAction("phase1:hidden")}
          aria-pressed={answer ? !answer.visible : false}
        >
          Hidden <kbd>H</kbd>
        </button>
        <button
          type="button"
          className="button button-big button-primary"
          onPointerDown={noFocusOnPointer}
          onClick={(e) => next(e.timeStamp)}
          disabled={!answer || atEnd}
          title={describeAction("phase1:next")}
        >
          Next <kbd>Enter</kbd>
        </button>
        <div className="zoom-controls" role="group" aria-label="Zoom">
          <button type="button" className="button icon" onPointerDown={noFocusOnPointer} onClick={() => zoomBy(1 / ZOOM_STEP)} title={describeAction("phase1:zoom-out")} aria-label="Zoom out">
            −
          </button>
          <span className="zoom-level" aria-live="polite">{zoom.toFixed(zoom < 10 ? 1 : 0)}×</span>
          <button type="button" className="button icon" onPointerDown={noFocusOnPointer} onClick={() => zoomBy(ZOOM_STEP)} title={describeAction("phase1:zoom-in")} aria-label="Zoom in">
            +
          </button>
          <button type="button" className="button" onPointerDown={noFocusOnPointer} onClick={() => controls.current?.resetZoom()} title={describeAction("phase1:zoom-reset")}>
            Fit
          </button>
          <button
            type="button"
            className={`button${loupe ? " is-active" : ""}`}
            onPointerDown={noFocusOnPointer}
            onClick={toggleLoupe}
            aria-pressed={loupe}
            title={describeAction("phase1:loupe")}
          >
            Magnifier
          </button>
        </div>
        {hint && (
          <p className="label-hint" role="alert">
            {hint}
          </p>
        )}
      </div>

      <div className={`submit-row card${progress.complete ? " submit-ready" : ""}`}>
        <div className="submit-progress">
          <div className="submit-progress-text">
            <strong data-testid="answered-count">
              {progress.answered} of {progress.total} frames answered
            </strong>{" "}
            <span className="muted small">{blocker ?? "All done — submit to get your completion code."}</span>
          </div>
          <ProgressStrip frames={frames} answers={answers} pos={pos} firstOpen={firstOpen} onJump={goTo} />
          {submitError && (
            <p className="notice notice-error" role="alert">
              {submitError}
            </p>
          )}
        </div>
        <button
          ref={submitRef}
          type="button"
          className="button button-big button-primary"
          disabled={submitting || !progress.complete}
          onClick={() => void submit()}
        >
          {submitting ? "Submitting…" : "Submit"}
        </button>
      </div>

      {help && <HelpOverlay onClose={() => setHelp(false)} map={phase1Keymap} />}
    </div>
  );
}
