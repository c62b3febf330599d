import { useCallback, useMemo, useState } from "react";
import { errorMessage } from "../../api/errors";
import { maskOverlayUrl, type QueryKind, type QueryPoint, type SamplingResult, type VideoObject } from "../../api/queriesApi";
import {
  useAddQuery,
  useDeleteQuery,
  useEditQuery,
  useVideoObjects,
  useVideoQueries,
} from "../../api/queriesHooks";
import type { Video } from "../../api/types";
import type { AnnotationLayers, BoxKind, SamplingBox } from "../../canvas";
import type { FrameAnnotations } from "../../components/FrameCanvas";
import type { Handlers } from "../../keymap";
import { toMarkers } from "./queryModel";

export type Tool = "select" | "add-query" | "draw-box";

const NO_QUERIES: QueryPoint[] = [];
const NO_OBJECTS: VideoObject[] = [];
const NO_BOXES: readonly SamplingBox[] = [];
const NO_FRAME_BOXES: ReadonlyMap<number, readonly SamplingBox[]> = new Map();

type FrameBoxes = ReadonlyMap<number, readonly SamplingBox[]>;

/** The admin's boxes survive a reload (per video, in this browser): drawing them takes a while. */
function boxStorageKey(videoId: number | string): string {
  return `tracklabel:boxes:${String(videoId)}`;
}

function loadBoxes(videoId: number | string): FrameBoxes {
  try {
    const raw = window.localStorage.getItem(boxStorageKey(videoId));
    if (!raw) return NO_FRAME_BOXES;
    const entries = JSON.parse(raw) as [number, SamplingBox[]][];
    return new Map(entries.filter(([t, list]) => Number.isInteger(t) && Array.isArray(list)));
  } catch {
    return NO_FRAME_BOXES;
  }
}

function storeBoxes(videoId: number | string, boxes: FrameBoxes): void {
  try {
    if (boxes.size === 0) window.localStorage.removeItem(boxStorageKey(videoId));
    else window.localStorage.setItem(boxStorageKey(videoId), JSON.stringify([...boxes]));
  } catch {
    // Storage full or disabled: the boxes stay for this visit.
  }
}

function withFrame(boxes: FrameBoxes, t: number, list: readonly SamplingBox[]): FrameBoxes {
  const next = new Map(boxes);
  if (list.length > 0) next.set(t, list);
  else next.delete(t);
  return next;
}

/**
 * State of the admin's query tools on the video page: what the annotation layer shows, the
 * selection, the tool, and the edits (each edit's refusal is kept to show the server's reason).
 */
export function useQueryTools(video: Video, drawnFrame: number | null, enabled: boolean) {
  const objectsQuery = useVideoObjects(video.id, enabled);
  const queriesQuery = useVideoQueries(video.id, enabled);
  const objects = objectsQuery.data ?? NO_OBJECTS;
  const queries = queriesQuery.data ?? NO_QUERIES;
  const hasMasks = objects.length > 0;

  const [chosenTool, setTool] = useState<Tool>("select");
  // Boxes are for videos without masks: once masks exist, the box tool is gone.
  const tool: Tool = chosenTool === "draw-box" && hasMasks ? "select" : chosenTool;
  const [selected, setSelected] = useState<number | null>(null);
  const [layers, setLayers] = useState<AnnotationLayers>({ masks: true, queries: true, otherFrames: false });
  // Boxes belong to the frame they were drawn on: objects move between frames.
  const [boxesByFrame, setBoxesByFrameState] = useState<FrameBoxes>(() => loadBoxes(video.id));
  const setBoxesByFrame = useCallback(
    (update: (b: FrameBoxes) => FrameBoxes) => {
      setBoxesByFrameState((b) => {
        const next = update(b);
        storeBoxes(video.id, next);
        return next;
      });
    },
    [video.id],
  );
  const boxes = (drawnFrame === null ? undefined : boxesByFrame.get(drawnFrame)) ?? NO_BOXES;
  const [boxKind, setBoxKind] = useState<BoxKind>("foreground");
  const [maskVersion, setMaskVersion] = useState(0);
  // A refusal belongs to the frame it happened on: it is not shown after changing frames.
  const [failure, setFailure] = useState<{ frame: number | null; message: string } | null>(null);
  if (failure && failure.frame !== drawnFrame) setFailure(null); // another frame: it is gone
  const actionError = failure?.message ?? null;
  const setActionError = useCallback((message: string | null) => setFailure(message === null ? null : { frame: drawnFrame, message }), [drawnFrame]);
  const [lastRun, setLastRun] = useState<SamplingResult | null>(null);

  const add = useAddQuery(video.id);
  const edit = useEditQuery(video.id);
  const remove = useDeleteQuery(video.id);

  const markers = useMemo(() => toMarkers(queries, objects), [queries, objects]);
  const onFrame = useMemo(() => queries.filter((q) => q.frame === drawnFrame), [queries, drawnFrame]);
  // A selection belongs to the frame on screen: on another frame nothing is selected.
  const selectedQuery = onFrame.find((q) => q.id === selected) ?? null;
  const selectedId = selectedQuery?.id ?? null;

  const select = useCallback(
    (id: number | null) => {
      setSelected(id);
      setActionError(null);
    },
    [setActionError],
  );

  const fail = useCallback(
    (what: string) => (err: unknown) => {
      setActionError(`${what}: ${errorMessage(err)}`);
    },
    [setActionError],
  );

  const onAdd = useCallback(
    (p: { frame: number; x: number; y: number }) => {
      setActionError(null);
      // One query per click, then back to selecting, with the new query selected to drag.
      setTool("select");
      add.mutate(p, { onSuccess: (q) => setSelected(q.id), onError: fail("Could not add the query") });
    },
    [add, fail, setActionError],
  );

  const onMove = useCallback(
    (id: number, to: { x: number; y: number }) => {
      setActionError(null);
      edit.mutate({ id, patch: { x: to.x, y: to.y } }, { onError: fail("Not moved") });
    },
    [edit, fail, setActionError],
  );

  const retype = useCallback(
    (id: number, kind: QueryKind) => {
      setActionError(null);
      edit.mutate({ id, patch: { kind } }, { onError: fail("Kind not changed") });
    },
    [edit, fail, setActionError],
  );

  // Labelled queries are locked: the UI offers no way to delete them (the server refuses too).
  const locked = selectedQuery?.labelled ?? false;
  const deleteSelected = useCallback(() => {
    if (selectedId === null || locked) return;
    setActionError(null);
    remove.mutate(selectedId, { onSuccess: () => setSelected(null), onError: fail("Not deleted") });
  }, [selectedId, locked, remove, fail, setActionError]);

  const onBox = useCallback(
    (b: SamplingBox, t: number) => setBoxesByFrame((m) => withFrame(m, t, [...(m.get(t) ?? []), b])),
    [setBoxesByFrame],
  );
  const onBoxMove = useCallback(
    (i: number, b: SamplingBox, t: number) => setBoxesByFrame((m) => withFrame(m, t, (m.get(t) ?? []).map((x, k) => (k === i ? b : x)))),
    [setBoxesByFrame],
  );
  /** Replace the boxes of frame t (remove one, clear them). */
  const setFrameBoxes = useCallback(
    (t: number, list: readonly SamplingBox[]) => setBoxesByFrame((m) => withFrame(m, t, list)),
    [setBoxesByFrame],
  );
  /** The explicit copy: frame `from`'s boxes onto frame `to`, to adjust there. */
  const copyBoxes = useCallback(
    (from: number, to: number) => setBoxesByFrame((m) => withFrame(m, to, [...(m.get(to) ?? []), ...(m.get(from) ?? [])])),
    [setBoxesByFrame],
  );

  const maskUrl = useMemo(
    () => (hasMasks ? (t: number) => maskOverlayUrl(video.id, t, maskVersion) : null),
    [hasMasks, video.id, maskVersion],
  );

  const annotations: FrameAnnotations | undefined = enabled
    ? {
        mode: tool,
        markers,
        selected: selectedId,
        layers,
        maskUrl,
        boxes: hasMasks ? NO_FRAME_BOXES : boxesByFrame,
        boxKind,
        onSelect: select,
        onAdd,
        onMove,
        onBox,
        onBoxMove,
      }
    : undefined;

  const toggleTool = (t: Tool) => setTool(tool === t ? "select" : t);
  const handlers: Handlers = enabled
    ? {
        "queries:add": () => toggleTool("add-query"),
        "queries:delete": deleteSelected,
        "queries:masks": () => setLayers((l) => ({ ...l, masks: !l.masks })),
        "app:close": () => {
          setTool("select");
          select(null);
        },
      }
    : {};

  return {
    enabled,
    video,
    objects,
    queries,
    onFrame,
    hasMasks,
    loading: objectsQuery.isPending || queriesQuery.isPending,
    loadError: objectsQuery.error ?? queriesQuery.error,
    drawnFrame,
    tool,
    setTool,
    toggleTool,
    selected: selectedQuery,
    /** The selected query is labelled: it cannot be moved, re-typed or deleted. */
    locked,
    select,
    layers,
    setLayers,
    /** The boxes of the frame on screen. */
    boxes,
    boxesByFrame,
    setFrameBoxes,
    copyBoxes,
    boxKind,
    setBoxKind,
    retype,
    deleteSelected,
    busy: add.isPending || edit.isPending || remove.isPending,
    actionError,
    lastRun,
    setLastRun,
    /** After a mask import: drop the decoded overlays of the old masks. */
    masksReplaced: () => {
      setMaskVersion((v) => v + 1);
      setLastRun(null);
    },
    annotations,
    handlers,
  };
}

export type QueryTools = ReturnType<typeof useQueryTools>;
