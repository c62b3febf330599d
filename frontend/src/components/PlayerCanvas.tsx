import { useEffect, useImperativeHandle, useRef, type RefObject } from "react";
import type { Motion } from "../canvas/FrameCache";
import type { Point } from "../canvas/geometry";
import { PlayerView, type LoupeMode, type PlayerMode, type PlayerQuery } from "../canvas/PlayerView";
import type { DrawnTrack } from "../canvas/trackDraw";

export interface PlayerControls {
  show: (t: number, motion?: Partial<Motion>) => void;
  redraw: () => void;
  setTracks: (tracks: DrawnTrack[], selected: number | null) => void;
  setTracksVisible: (visible: boolean) => void;
  zoomBy: (factor: number) => void;
  resetZoom: () => void;
  setLoupe: (mode: LoupeMode, on: boolean) => void;
  followPoint: () => void;
  play: (direction?: 1 | -1) => void;
  pause: () => void;
  readonly isPlaying: boolean;
  readonly shownFrame: number | null;
  readonly zoom: number;
  readonly memory: { cached: number; capacity: number; boundBytes: number };
}

export interface PlayerCanvasProps {
  video: { id: number; width: number; height: number; num_frames: number; fps: number };
  frameUrl: (t: number) => string;
  query: PlayerQuery | null;
  /** The frame shown first; later frames are shown through `controls.show`. */
  initialFrame: number;
  mode: PlayerMode;
  controls: RefObject<PlayerControls | null>;
  label: string;
  onDrawn?: (frame: number) => void;
  onPlace?: (frame: number, point: Point) => void;
  onLoadingChange?: (loading: boolean) => void;
  onPlayingChange?: (playing: boolean) => void;
  onZoom?: (zoom: number) => void;
  onError?: (frame: number, error: unknown) => void;
  children?: React.ReactNode;
}

/**
 * The one React wrapper around PlayerView (STYLE rule 11). The page drives it through
 * `controls` (stepping must not wait for a React render) and hears back through the props.
 */
export function PlayerCanvas(props: PlayerCanvasProps) {
  const { video, frameUrl, query, mode, controls } = props;
  const main = useRef<HTMLCanvasElement>(null);
  const overlay = useRef<HTMLCanvasElement>(null);
  const viewRef = useRef<PlayerView | null>(null);
  const callbacks = useRef(props);
  const initial = useRef({ frame: props.initialFrame, frameUrl, query, mode });

  useEffect(() => {
    callbacks.current = props;
  });

  const { id, width, height, num_frames: numFrames, fps } = video;
  useEffect(() => {
    if (!main.current || !overlay.current) return;
    const init = initial.current;
    const view = new PlayerView(
      { main: main.current, overlay: overlay.current },
      { video: { width, height, numFrames, fps }, frameUrl: init.frameUrl, query: init.query },
    );
    viewRef.current = view;
    const offs = [
      view.on("drawn", (f) => callbacks.current.onDrawn?.(f)),
      view.on("place", (f, p) => callbacks.current.onPlace?.(f, p)),
      view.on("loading", (l) => callbacks.current.onLoadingChange?.(l)),
      view.on("playing", (p) => callbacks.current.onPlayingChange?.(p)),
      view.on("zoom", (z) => callbacks.current.onZoom?.(z)),
      view.on("error", (f, e) => callbacks.current.onError?.(f, e)),
    ];
    view.setMode(init.mode);
    view.show(init.frame);
    return () => {
      for (const off of offs) off();
      view.dispose();
      viewRef.current = null;
    };
  }, [id, width, height, numFrames, fps]);

  useEffect(() => {
    viewRef.current?.setMode(mode);
  }, [mode]);

  useImperativeHandle(
    controls,
    () => ({
      show: (t, motion) => viewRef.current?.show(t, motion),
      redraw: () => viewRef.current?.redraw(),
      setTracks: (tracks, selected) => viewRef.current?.setTracks(tracks, selected),
      setTracksVisible: (v) => viewRef.current?.setTracksVisible(v),
      zoomBy: (f) => viewRef.current?.zoomBy(f),
      resetZoom: () => viewRef.current?.resetZoom(),
      setLoupe: (m, on) => viewRef.current?.setLoupe(m, on),
      followPoint: () => viewRef.current?.followPoint(),
      play: (d) => viewRef.current?.startPlayback(d),
      pause: () => viewRef.current?.stopPlayback(),
      get isPlaying() {
        return viewRef.current?.isPlaying ?? false;
      },
      get shownFrame() {
        return viewRef.current?.shownFrame ?? null;
      },
      get zoom() {
        return viewRef.current?.zoom ?? 1;
      },
      get memory() {
        return viewRef.current?.memory ?? { cached: 0, capacity: 0, boundBytes: 0 };
      },
    }),
    [],
  );

  return (
    <div className="player-stage">
      <canvas ref={main} className="player-canvas" role="img" aria-label={props.label} />
      <canvas ref={overlay} className="player-overlay" aria-hidden="true" />
      {props.children}
    </div>
  );
}
