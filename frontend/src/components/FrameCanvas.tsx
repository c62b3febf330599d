import { useEffect, useImperativeHandle, useLayoutEffect, useRef, type RefObject } from "react";
import { mediaUrls } from "../api/endpoints";
import type { Video } from "../api/types";
import {
  FrameStage,
  type AnnotationLayers,
  type BoxKind,
  type Marker,
  type SamplingBox,
  type StageMode,
} from "../canvas";
import type { Point } from "../canvas/geometry";
import type { DrawnTrack } from "../canvas/trackDraw";

/** Zoom and loupe commands (keys and buttons drive them without a React render). */
export interface StageControls {
  zoomBy: (factor: number) => void;
  resetZoom: () => void;
  toggleLoupe: () => boolean;
  readonly zoom: number;
}

/** What the annotation layer over the frame shows and how it reacts to the pointer. */
export interface FrameAnnotations {
  mode: StageMode;
  markers: readonly Marker[];
  selected: number | null;
  layers: AnnotationLayers;
  /** URL of frame t's mask overlay; null when the video has no masks. Keep it stable. */
  maskUrl: ((t: number) => string) | null;
  /** Sampling boxes per frame (each frame shows only its own). Keep it stable. */
  boxes?: ReadonlyMap<number, readonly SamplingBox[]>;
  /** Kind of the next box drawn in "draw-box" mode. */
  boxKind?: BoxKind;
  onSelect?: (id: number | null) => void;
  onAdd?: (point: { frame: number; x: number; y: number }) => void;
  onMove?: (id: number, to: Point) => void;
  onBox?: (box: SamplingBox, frame: number) => void;
  onBoxMove?: (index: number, box: SamplingBox, frame: number) => void;
}

export interface FrameCanvasProps {
  video: Pick<Video, "id" | "width" | "height" | "num_frames" | "name">;
  /** Frame index to show; the canvas keeps the previous frame until this one is decoded. */
  frame: number;
  prefetchRadius?: number;
  onDrawn?: (index: number) => void;
  onLoadingChange?: (loading: boolean) => void;
  onError?: (index: number, error: unknown) => void;
  /** Masks, queries and boxes drawn over the frame (a second, transparent canvas). */
  annotations?: FrameAnnotations;
  /** Tracks drawn over the frame (on the annotation canvas); keep the array stable. */
  tracks?: readonly DrawnTrack[];
  tracksShown?: boolean;
  controls?: RefObject<StageControls | null>;
  onZoom?: (zoom: number) => void;
}

const NO_BOXES: ReadonlyMap<number, readonly SamplingBox[]> = new Map();
const NO_TRACKS: readonly DrawnTrack[] = [];

/**
 * The one React wrapper around the canvas layer (STYLE rule 11): it owns a FrameStage for the
 * lifetime of the video and forwards its events as props. No drawing logic lives here.
 */
export function FrameCanvas({
  video,
  frame,
  prefetchRadius,
  onDrawn,
  onLoadingChange,
  onError,
  annotations,
  tracks = NO_TRACKS,
  tracksShown = true,
  controls,
  onZoom,
}: FrameCanvasProps) {
  const canvasRef = useRef<HTMLCanvasElement>(null);
  const overlayRef = useRef<HTMLCanvasElement>(null);
  const stageRef = useRef<FrameStage | null>(null);
  const frameRef = useRef(frame);
  const callbacks = useRef({ onDrawn, onLoadingChange, onError, onZoom });
  const latest = useRef(annotations);
  const latestTracks = useRef({ tracks, tracksShown });

  useEffect(() => {
    callbacks.current = { onDrawn, onLoadingChange, onError, onZoom };
    latestTracks.current = { tracks, tracksShown };
    latest.current = annotations;
  });

  const { id, width, height, num_frames: numFrames } = video;
  const hasOverlay = annotations !== undefined;
  useEffect(() => {
    const canvas = canvasRef.current;
    if (!canvas) return;
    const stage = new FrameStage(canvas, {
      video: { width, height, numFrames },
      frameUrl: (t) => mediaUrls.frame(id, t),
      prefetchRadius,
      overlay: overlayRef.current ?? undefined,
    });
    stageRef.current = stage;
    const offs = [
      stage.on("drawn", (i) => callbacks.current.onDrawn?.(i)),
      stage.on("loading", (l) => callbacks.current.onLoadingChange?.(l)),
      stage.on("error", (i, e) => callbacks.current.onError?.(i, e)),
      stage.on("zoom", (z) => callbacks.current.onZoom?.(z)),
    ];
    const layer = stage.annotations;
    const a = latest.current;
    if (layer && a) {
      offs.push(
        layer.on("select", (sel) => latest.current?.onSelect?.(sel)),
        layer.on("add", (p) => latest.current?.onAdd?.(p)),
        layer.on("move", (qid, to) => latest.current?.onMove?.(qid, to)),
        layer.on("box", (b, t) => latest.current?.onBox?.(b, t)),
        layer.on("boxMove", (i, b, t) => latest.current?.onBoxMove?.(i, b, t)),
      );
      stage.setMode(a.mode);
      layer.setMarkers(a.markers);
      layer.setSelected(a.selected);
      layer.setLayers(a.layers);
      layer.setMaskSource(a.maskUrl);
      layer.setBoxes(a.boxes ?? NO_BOXES, a.boxKind ?? "foreground");
      layer.setTracks(latestTracks.current.tracks, latestTracks.current.tracksShown);
    }
    stage.show(frameRef.current);
    return () => {
      for (const off of offs) off();
      stage.dispose();
      stageRef.current = null;
    };
  }, [id, width, height, numFrames, prefetchRadius, hasOverlay]);

  // Layout effect: the new frame is requested before the browser paints this render.
  useLayoutEffect(() => {
    if (frameRef.current === frame) return;
    frameRef.current = frame;
    stageRef.current?.show(frame);
  }, [frame]);

  const mode = annotations?.mode ?? "view";
  const markers = annotations?.markers;
  const selected = annotations?.selected ?? null;
  const { masks = false, queries = true, otherFrames = false } = annotations?.layers ?? {};
  const maskUrl = annotations?.maskUrl ?? null;
  const boxes = annotations?.boxes ?? NO_BOXES;
  const boxKind = annotations?.boxKind ?? "foreground";
  useLayoutEffect(() => {
    stageRef.current?.setMode(mode);
  }, [mode]);
  useLayoutEffect(() => {
    if (markers) stageRef.current?.annotations?.setMarkers(markers);
  }, [markers]);
  useLayoutEffect(() => {
    stageRef.current?.annotations?.setSelected(selected);
  }, [selected]);
  useLayoutEffect(() => {
    stageRef.current?.annotations?.setLayers({ masks, queries, otherFrames });
  }, [masks, queries, otherFrames]);
  useLayoutEffect(() => {
    stageRef.current?.annotations?.setMaskSource(maskUrl);
  }, [maskUrl]);
  useLayoutEffect(() => {
    stageRef.current?.annotations?.setBoxes(boxes, boxKind);
  }, [boxes, boxKind]);
  useLayoutEffect(() => {
    stageRef.current?.setTracks(tracks, tracksShown);
  }, [tracks, tracksShown]);

  useImperativeHandle(
    controls,
    () => ({
      zoomBy: (f) => stageRef.current?.zoomBy(f),
      resetZoom: () => stageRef.current?.resetZoom(),
      toggleLoupe: () => {
        const s = stageRef.current;
        if (!s) return false;
        s.setLoupe(!s.loupe);
        return s.loupe;
      },
      get zoom() {
        return stageRef.current?.zoom ?? 1;
      },
    }),
    [],
  );

  return (
    <>
      <canvas ref={canvasRef} className="frame-canvas" role="img" aria-label={`Frame ${frame} of ${video.name}`} />
      {hasOverlay && (
        <canvas
          ref={overlayRef}
          className="annotation-canvas"
          role="img"
          aria-label="Query overlay"
        />
      )}
    </>
  );
}
