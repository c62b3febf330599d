import { useEffect, useImperativeHandle, useLayoutEffect, useRef, type RefObject } from "react";
import { mediaUrls } from "../api/endpoints";
import type { Point } from "../canvas/geometry";
import { PairView, type PairAnswer, type PairMode, type PairQuery } from "../canvas/PairView";
import { cachedFrameLoader } from "../phase1/offlineFrames";

const PREFETCH_RADIUS = 4;

export interface PairControls {
  zoomBy: (factor: number) => void;
  resetZoom: () => void;
  setLoupe: (on: boolean) => void;
  retry: () => void;
}

export interface PairCanvasProps {
  video: { id: number; width: number; height: number; num_frames: number };
  query: PairQuery;
  frame: number;
  answer: PairAnswer | null;
  /** The next frames in the worker's order, fetched ahead. */
  upcoming: readonly number[];
  mode: PairMode;
  referenceCaption: React.ReactNode;
  currentCaption: React.ReactNode;
  currentBadge?: React.ReactNode;
  controls?: RefObject<PairControls | null>;
  onPlace?: (frame: number, point: Point, event: { timeStamp: number }) => void;
  onDrawn?: (frame: number) => void;
  onLoadingChange?: (loading: boolean) => void;
  onError?: (frame: number, error: unknown) => void;
  onZoom?: (zoom: number) => void;
}

/**
 * The one React wrapper around the phase-1 canvas layer (STYLE rule 11): it owns a PairView for
 * the lifetime of the assignment and forwards its events as props. No drawing logic lives here.
 */
export function PairCanvas(props: PairCanvasProps) {
  const { video, query, frame, answer, upcoming, mode, controls } = props;
  const refCanvas = useRef<HTMLCanvasElement>(null);
  const curCanvas = useRef<HTMLCanvasElement>(null);
  const overlay = useRef<HTMLCanvasElement>(null);
  const viewRef = useRef<PairView | null>(null);
  const latest = useRef({ frame, answer, upcoming, mode });
  const callbacks = useRef(props);

  useEffect(() => {
    callbacks.current = props;
  });

  const { id, width, height, num_frames: numFrames } = video;
  const { frame: qFrame, x: qx, y: qy, bbox } = query;
  const bboxKey = bbox ? bbox.join(",") : "";
  useEffect(() => {
    if (!refCanvas.current || !curCanvas.current || !overlay.current) return;
    const view = new PairView(
      { reference: refCanvas.current, current: curCanvas.current, overlay: overlay.current },
      {
        video: { width, height, numFrames },
        query: { frame: qFrame, x: qx, y: qy, bbox: bboxKey ? bboxKey.split(",").map(Number) : null },
        load: cachedFrameLoader((t) => mediaUrls.frame(id, t)),
        // The worker moves one frame at a time, seconds apart: a few decoded frames ahead and
        // behind are plenty (1080p bitmaps are 8 MB each).
        prefetchRadius: PREFETCH_RADIUS,
      },
    );
    viewRef.current = view;
    const offs = [
      view.on("place", (f, p, e) => callbacks.current.onPlace?.(f, p, e)),
      view.on("drawn", (f) => callbacks.current.onDrawn?.(f)),
      view.on("loading", (l) => callbacks.current.onLoadingChange?.(l)),
      view.on("error", (f, e) => callbacks.current.onError?.(f, e)),
      view.on("zoom", (z) => callbacks.current.onZoom?.(z)),
    ];
    const l = latest.current;
    view.setMode(l.mode);
    view.show(l.frame, l.answer, l.upcoming);
    return () => {
      for (const off of offs) off();
      view.dispose();
      viewRef.current = null;
    };
  }, [id, width, height, numFrames, qFrame, qx, qy, bboxKey]);

  useImperativeHandle(
    controls,
    () => ({
      zoomBy: (f) => viewRef.current?.zoomBy(f),
      resetZoom: () => viewRef.current?.resetZoom(),
      setLoupe: (on) => viewRef.current?.setLoupe(on),
      retry: () => viewRef.current?.retry(),
    }),
    [],
  );

  // Layout effects: the next frame is requested (and painted when cached) before the browser
  // paints this render.
  useLayoutEffect(() => {
    const prev = latest.current;
    latest.current = { frame, answer, upcoming, mode };
    const view = viewRef.current;
    if (!view) return;
    if (prev.mode !== mode) view.setMode(mode);
    if (prev.frame !== frame) view.show(frame, answer, upcoming);
    else if (prev.answer !== answer) view.setAnswer(answer);
  }, [frame, answer, upcoming, mode]);

  return (
    <div className="pair">
      <figure className="pair-panel pair-panel-reference">
        <figcaption className="pair-caption">{props.referenceCaption}</figcaption>
        <div className="pair-stage">
          <canvas
            ref={refCanvas}
            className="pair-canvas pair-reference-canvas"
            role="img"
            aria-label="Reference frame: the yellow arrow points at the point to find"
          />
        </div>
      </figure>
      <figure className="pair-panel pair-panel-current">
        <figcaption className="pair-caption">{props.currentCaption}</figcaption>
        <div className="pair-stage">
          <canvas
            ref={curCanvas}
            className="pair-canvas pair-current-canvas"
            role="img"
            aria-label="Frame to label: click the point here"
          />
          <canvas ref={overlay} className="pair-overlay" aria-hidden="true" />
          {props.currentBadge}
        </div>
      </figure>
    </div>
  );
}
