import { useEffect, useLayoutEffect, useRef } from "react";
import { mediaUrls } from "../api/endpoints";
import type { Video } from "../api/types";
import { FrameStage } from "../canvas";

export interface FrameCanvasProps {
  video: Pick<Video, "id" | "width" | "height" | "num_frames" | "name">;
  /** Frame index to show; the canvas keeps the previous frame until this one is decoded. */
  frame: number;
  prefetchRadius?: number;
  onDrawn?: (index: number) => void;
  onLoadingChange?: (loading: boolean) => void;
  onError?: (index: number, error: unknown) => void;
}

/**
 * The one React wrapper around the canvas layer (STYLE rule 11): it owns a FrameStage for the
 * lifetime of the video and forwards its events as props. No drawing logic lives here.
 */
export function FrameCanvas({ video, frame, prefetchRadius, onDrawn, onLoadingChange, onError }: FrameCanvasProps) {
  const canvasRef = useRef<HTMLCanvasElement>(null);
  const stageRef = useRef<FrameStage | null>(null);
  const frameRef = useRef(frame);
  const callbacks = useRef({ onDrawn, onLoadingChange, onError });

  useEffect(() => {
    callbacks.current = { onDrawn, onLoadingChange, onError };
  }, [onDrawn, onLoadingChange, onError]);

  const { id, width, height, num_frames: numFrames } = video;
  useEffect(() => {
    const canvas = canvasRef.current;
    if (!canvas) return;
    const stage = new FrameStage(canvas, {
      video: { width, height, numFrames },
      frameUrl: (t) => mediaUrls.frame(id, t),
      prefetchRadius,
    });
    stageRef.current = stage;
    const offs = [
      stage.on("drawn", (i) => callbacks.current.onDrawn?.(i)),
      stage.on("loading", (l) => callbacks.current.onLoadingChange?.(l)),
      stage.on("error", (i, e) => callbacks.current.onError?.(i, e)),
    ];
    stage.show(frameRef.current);
    return () => {
      for (const off of offs) off();
      stage.dispose();
      stageRef.current = null;
    };
  }, [id, width, height, numFrames, prefetchRadius]);

  // Layout effect: the new frame is requested before the browser paints this render.
  useLayoutEffect(() => {
    if (frameRef.current === frame) return;
    frameRef.current = frame;
    stageRef.current?.show(frame);
  }, [frame]);

  return (
    <canvas
      ref={canvasRef}
      className="frame-canvas"
      role="img"
      aria-label={`Frame ${frame} of ${video.name}`}
    />
  );
}
