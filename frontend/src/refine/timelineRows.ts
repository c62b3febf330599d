import type { Comparison } from "../api/refineApi";
import type { TimelineRow } from "../canvas/TimelineView";
import { NOT_FILLED_COLOUR } from "../canvas/trackDraw";
import { PROVENANCE } from "./provenance";
import type { TrackEditor } from "./trackEditor";
import type { ViewedFrames } from "./viewedFrames";

/** The player's timeline rows, as data over the editor and the viewed frames (drawn live). */

export const TIMELINE_COLOURS = {
  visible: "#2fbf71",
  hidden: "#5b6472",
  notLabelled: "#d9a400",
  edited: "#4d8dff",
  notViewed: "#8a3b3b",
  proposed: "#a45cff",
  confirmed: "#d9c2ff",
  notFilled: NOT_FILLED_COLOUR,
};

/** The assist row's colour of a provenance code (null: a person's frame). */
export function provenanceColour(code: number | undefined): string | null {
  if (code === PROVENANCE.unconfirmed) return TIMELINE_COLOURS.proposed;
  if (code === PROVENANCE.confirmed) return TIMELINE_COLOURS.confirmed;
  if (code === PROVENANCE.notFilled) return TIMELINE_COLOURS.notFilled;
  return null;
}

/** Phase-1 disagreement as a colour: the spread of the workers' clicks in px. */
export function spreadColour(px: number | null | undefined): string | null {
  if (px === null || px === undefined) return null;
  if (px < 2) return "#2b3a4a";
  if (px < 5) return "#5d6f3a";
  if (px < 10) return "#a77a1d";
  if (px < 20) return "#c8561f";
  return "#e02b2b";
}

export function playerRows(
  editor: TrackEditor,
  viewed: ViewedFrames,
  phase1: { spread: readonly (number | null)[] | null; answers: readonly number[] | null },
  options: { assist: boolean } = { assist: false },
): TimelineRow[] {
  const { vis, provenance } = editor.arrays;
  const machineMade = (t: number) => provenance[t] === PROVENANCE.unconfirmed || provenance[t] === PROVENANCE.notFilled;
  const { spread, answers } = phase1;
  const rows: TimelineRow[] = [
    {
      id: "visibility",
      label: "Visible / hidden",
      height: 14,
      kind: "cells",
      colour: (t) => {
        if (vis[t] === 1) return TIMELINE_COLOURS.visible;
        if (answers && answers[t] === 0 && t !== editor.queryFrame && !editor.isEdited(t)) return TIMELINE_COLOURS.notLabelled;
        return TIMELINE_COLOURS.hidden;
      },
      // Visible or hidden as an assist proposed it (or left it): nobody has checked it yet.
      hatch: machineMade,
    },
  ];
  if (options.assist || provenance.some((c) => c !== PROVENANCE.human)) {
    rows.push({ id: "assist", label: "Assist", height: 10, kind: "cells", colour: (t) => provenanceColour(provenance[t]), hatch: machineMade });
  }
  if (spread) rows.push({ id: "spread", label: "Phase-1 spread", height: 10, kind: "cells", colour: (t) => spreadColour(spread[t]) });
  rows.push(
    { id: "edited", label: "Edited now", height: 10, kind: "cells", colour: (t) => (editor.isEdited(t) ? TIMELINE_COLOURS.edited : null) },
    { id: "viewed", label: "Not viewed yet", height: 10, kind: "cells", colour: (t) => (viewed.has(t) ? null : TIMELINE_COLOURS.notViewed) },
  );
  return rows;
}

/** Timeline rows of a comparison: pixels moved (bars, 10 px = full height) and visibility flips. */
export function comparisonRows(c: Comparison): TimelineRow[] {
  return [
    {
      id: "moved",
      label: "Moved (px)",
      height: 16,
      kind: "bars",
      barColour: "#ff8a3d",
      value: (t) => {
        const m = c.moved_px[t];
        return m === null || m === undefined || m <= 0.5 ? null : Math.min(1, m / 10);
      },
    },
    {
      id: "flips",
      label: "Visibility flips",
      height: 9,
      kind: "cells",
      colour: (t) => (c.flips[t] === 1 ? "#b388ff" : c.flips[t] === 2 ? "#4dd0e1" : null),
    },
  ];
}

