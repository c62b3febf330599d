import { memo } from "react";
import type { Answers } from "../../phase1/labelling";

/**
 * One cell per frame of the segment, in the worker's order: answered (visible / hidden),
 * not yet, and the current one. Answered frames and the first open one can be jumped to.
 */
export const ProgressStrip = memo(function ProgressStrip({
  frames,
  answers,
  pos,
  firstOpen,
  onJump,
}: {
  frames: readonly number[];
  answers: Answers;
  pos: number;
  firstOpen: number;
  onJump: (pos: number) => void;
}) {
  return (
    <div className="progress-strip" role="group" aria-label="Frames of this task">
      {frames.map((f, i) => {
        const a = answers.get(f);
        const state = a ? (a.visible ? "visible" : "hidden") : "open";
        const reachable = a !== undefined || i === firstOpen;
        return (
          <button
            key={f}
            type="button"
            tabIndex={-1}
            className={`strip-cell strip-${state}${i === pos ? " strip-current" : ""}`}
            disabled={!reachable}
            title={`Frame ${String(i + 1)} (video frame ${String(f)}): ${a ? (a.visible ? "point placed" : "hidden") : "no answer yet"}`}
            aria-label={`Go to frame ${String(i + 1)}`}
            onPointerDown={(e) => {
              e.preventDefault();
            }}
            onClick={() => {
              onJump(i);
            }}
          />
        );
      })}
    </div>
  );
});
