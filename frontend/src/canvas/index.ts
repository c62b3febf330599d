/** Public surface of the framework-free canvas layer. */
export { FrameStage, type FrameStageEvents, type FrameStageOptions, type StageMode } from "./FrameStage";
export { FrameView, type FrameBitmap } from "./FrameView";
export { FrameCache, DEFAULT_PREFETCH_RADIUS, imageBitmapLoader, prefetchOrder, isAbortError } from "./FrameCache";
export * as geometry from "./geometry";
