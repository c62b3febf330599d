import { useEffect, useRef } from "react";
import { TimelineView, type TimelineRow } from "../canvas/TimelineView";

/** React wrapper around TimelineView: the rows' labels in the DOM, the marks on the canvas. */
export function TimelineCanvas({
  numFrames,
  rows,
  cursor,
  queryFrame,
  version,
  onSeek,
}: {
  numFrames: number;
  rows: TimelineRow[];
  cursor: number;
  queryFrame: number | null;
  /** Changes whenever the rows' data changed (repaint). */
  version: number;
  onSeek: (frame: number, phase: "start" | "move" | "end") => void;
}) {
  const canvas = useRef<HTMLCanvasElement>(null);
  const view = useRef<TimelineView | null>(null);
  const seek = useRef(onSeek);
  useEffect(() => {
    seek.current = onSeek;
  });
  useEffect(() => {
    if (!canvas.current) return;
    const v = new TimelineView(canvas.current, numFrames);
    view.current = v;
    const off = v.onSeek((f, p) => {
      seek.current(f, p);
    });
    return () => {
      off();
      v.dispose();
      view.current = null;
    };
  }, [numFrames]);
  useEffect(() => {
    view.current?.setRows(rows);
  }, [rows]);
  useEffect(() => {
    view.current?.redraw();
  }, [version]);
  useEffect(() => {
    view.current?.setCursor(cursor);
  }, [cursor]);
  useEffect(() => {
    view.current?.setQueryFrame(queryFrame);
  }, [queryFrame]);
  const height = TimelineView.heightOf(rows);
  return (
    <div className="timeline">
      <div className="timeline-labels" aria-hidden="true" style={{ height }}>
        {rows.map((r) => (
          <span key={r.id} style={{ height: r.height }}>
            {r.label}
          </span>
        ))}
      </div>
      <canvas
        ref={canvas}
        className="timeline-canvas"
        style={{ height }}
        role="slider"
        aria-label="Timeline: click or drag to go to a frame"
        aria-valuemin={0}
        aria-valuemax={numFrames - 1}
        aria-valuenow={cursor}
        tabIndex={-1}
      />
    </div>
  );
}
