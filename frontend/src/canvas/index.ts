/** Public surface of the framework-free canvas layer. */
export { FrameStage, type FrameStageEvents, type FrameStageOptions, type StageMode } from "./FrameStage";
export { ZoomView, type FrameBitmap } from "./ZoomView";
export { FrameCache, DEFAULT_PREFETCH_RADIUS, imageBitmapLoader, prefetchOrder, isAbortError } from "./FrameCache";
export {
  AnnotationLayer,
  type AnnotationEvents,
  type AnnotationLayers,
  type AnnotationMode,
  type BoxKind,
  type SamplingBox,
} from "./AnnotationLayer";
export { MARKER_KINDS, MARKER_STYLES, type Marker, type MarkerKind, type MarkerShape } from "./annotations";
export * as geometry from "./geometry";
