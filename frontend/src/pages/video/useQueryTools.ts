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
const NO_BOXES: SamplingBox[] = [];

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
  const [boxes, setBoxes] = useState<SamplingBox[]>([]);
  const [boxKind, setBoxKind] = useState<BoxKind>("foreground");
  const [maskVersion, setMaskVersion] = useState(0);
  const [actionError, setActionError] = useState<string | null>(null);
  const [lastRun, setLastRun] = useState<SamplingResult | null>(null);

  const add = useAddQuery(video.id);
  const edit = useEditQuery(video.id);
  const remove = useDeleteQuery(video.id);

  const markers = useMemo(() => toMarkers(queries, objects), [queries, objects]);
  const onFrame = useMemo(() => queries.filter((q) => q.frame === drawnFrame), [queries, drawnFrame]);
  // A selection belongs to the frame on screen: on another frame nothing is selected.
  const selectedQuery = onFrame.find((q) => q.id === selected) ?? null;
  const selectedId = selectedQuery?.id ?? null;

  const select = useCallback((id: number | null) => {
    setSelected(id);
    setActionError(null);
  }, []);

  const fail = useCallback((what: string) => (err: unknown) => {
    setActionError(`${what}: ${errorMessage(err)}`);
  }, []);

  const onAdd = useCallback(
    (p: { frame: number; x: number; y: number }) => {
      setActionError(null);
      // One query per click, then back to selecting, with the new query selected to drag.
      setTool("select");
      add.mutate(p, { onSuccess: (q) => setSelected(q.id), onError: fail("Could not add the query") });
    },
    [add, fail],
  );

  const onMove = useCallback(
    (id: number, to: { x: number; y: number }) => {
      setActionError(null);
      edit.mutate({ id, patch: { x: to.x, y: to.y } }, { onError: fail("Not moved") });
    },
    [edit, fail],
  );

  const retype = useCallback(
    (id: number, kind: QueryKind) => {
      setActionError(null);
      edit.mutate({ id, patch: { kind } }, { onError: fail("Kind not changed") });
    },
    [edit, fail],
  );

  const deleteSelected = useCallback(() => {
    if (selectedId === null) return;
    setActionError(null);
    remove.mutate(selectedId, { onSuccess: () => setSelected(null), onError: fail("Not deleted") });
  }, [selectedId, remove, fail]);

  const onBox = useCallback((b: SamplingBox) => setBoxes((list) => [...list, b]), []);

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
        boxes: hasMasks ? NO_BOXES : boxes,
        boxKind,
        onSelect: select,
        onAdd,
        onMove,
        onBox,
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
    select,
    layers,
    setLayers,
    boxes,
    setBoxes,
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
