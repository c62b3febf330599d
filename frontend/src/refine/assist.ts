import type { AssistAnswer, AssistBody, AssistMode } from "../api/refineApi";
import { PROVENANCE, spanAround, type ProvenanceCode } from "./provenance";
import type { TrackEditor } from "./trackEditor";

/**
 * The player's side of track assist, as pure functions over the editor: which span a press of
 * the assist key asks for, what a confirm of the span covers, and where the next frame that
 * still needs a person is.
 */

export type AssistPlan = { body: AssistBody } | { refused: string };

export const NEEDS_KEYFRAMES =
  "Assist fills the frames between two keyframes: place the point by hand in a frame before and in a frame after this one (the query frame counts).";

/** The request for the span around frame t (its two keyframes). */
export function planAssist(editor: TrackEditor, t: number, mode: AssistMode): AssistPlan {
  const keys = editor.keyframes();
  const span = spanAround(
    keys.map((k) => k.frame),
    t,
  );
  if (!span) return { refused: NEEDS_KEYFRAMES };
  if (span.end - span.start < 2) return { refused: "There is no frame between these two keyframes to fill." };
  return {
    body: { keyframes: keys.filter((k) => k.frame >= span.start && k.frame <= span.end), start: span.start, end: span.end, mode },
  };
}

/** The unconfirmed proposals of the span around frame t. */
export function spanProposals(editor: TrackEditor, t: number): number[] {
  const span = spanAround(
    editor.keyframes().map((k) => k.frame),
    t,
  );
  if (!span) return editor.provenance(t) === PROVENANCE.unconfirmed ? [t] : [];
  return editor.framesWith(PROVENANCE.unconfirmed, span.start, span.end);
}

/** The nearest frame after (dir 1) or before (dir -1) t that still needs a person: an unconfirmed proposal or a frame assist left unfilled. */
export function nextToCheck(codes: ArrayLike<number>, t: number, dir: 1 | -1): number | null {
  for (let f = t + dir; f >= 0 && f < codes.length; f += dir) {
    const c = codes[f];
    if (c === PROVENANCE.unconfirmed || c === PROVENANCE.notFilled) return f;
  }
  return null;
}

/** One line on what an assist did, for the player's hint. */
export function assistSummary(a: AssistAnswer): string {
  const n = { proposed: 0, uncertain: 0, not_filled: 0, keyframe: 0 };
  for (const f of a.frames) n[f.status] += 1;
  const parts = [`${String(n.proposed)} proposed`];
  if (n.uncertain > 0) parts.push(`${String(n.uncertain)} uncertain`);
  if (n.not_filled > 0) parts.push(`${String(n.not_filled)} not filled (a hidden keyframe)`);
  const todo = n.uncertain + n.not_filled > 0 ? "; place the unfilled frames by hand" : "";
  return `Assist (${a.mode}), frames ${String(a.start + 1)}–${String(a.end + 1)}: ${parts.join(", ")}. C confirms a proposal${todo}.`;
}

/** The badge on the frame: what this frame's position is, when it is not plainly a person's. */
export function provenanceBadge(code: ProvenanceCode): { text: string; className: string } | null {
  if (code === PROVENANCE.unconfirmed) return { text: "Proposed by assist: C confirms it, an edit makes it yours", className: "stage-badge badge-proposed" };
  if (code === PROVENANCE.notFilled) return { text: "Not filled by assist: place the point (or H)", className: "stage-badge badge-not-filled" };
  if (code === PROVENANCE.confirmed) return { text: "Confirmed proposal", className: "stage-badge badge-confirmed" };
  return null;
}
