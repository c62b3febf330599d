import type { Assignment, ServerAnswer } from "../api/phase1Api";
import type { OutboxEntry } from "./outbox";

/** Pure rules of the phase-1 task: resuming, moving between frames, when it can be submitted. */

export interface LocalAnswer {
  visible: boolean;
  x: number | null;
  y: number | null;
}

export type Answers = ReadonlyMap<number, LocalAnswer>;

/**
 * What the worker has answered: the server's latest answer per frame, overridden by answers
 * still in the local outbox (those were made later: the outbox only holds what the server has
 * not confirmed, and one entry per frame, the newest). Frames outside the segment are ignored.
 */
export function mergeAnswers(
  frames: readonly number[],
  server: readonly ServerAnswer[],
  local: readonly OutboxEntry[],
): Map<number, LocalAnswer> {
  const inSegment = new Set(frames);
  const out = new Map<number, LocalAnswer>();
  for (const a of server) {
    if (inSegment.has(a.frame)) out.set(a.frame, { visible: a.visible, x: a.x, y: a.y });
  }
  for (const e of local) {
    if (inSegment.has(e.frame)) out.set(e.frame, { visible: e.visible, x: e.x, y: e.y });
  }
  return out;
}

/** Index (in the segment order) of the first frame without an answer; -1 when all are done. */
export function firstUnanswered(frames: readonly number[], answers: Answers): number {
  return frames.findIndex((f) => !answers.has(f));
}

/** Where a returning worker starts: the first unanswered frame, else the last one. */
export function resumePosition(frames: readonly number[], answers: Answers): number {
  const i = firstUnanswered(frames, answers);
  return i >= 0 ? i : Math.max(0, frames.length - 1);
}

export interface Progress {
  answered: number;
  total: number;
  complete: boolean;
}

export function progressOf(frames: readonly number[], answers: Answers): Progress {
  const answered = frames.reduce((n, f) => n + (answers.has(f) ? 1 : 0), 0);
  return { answered, total: frames.length, complete: frames.length > 0 && answered === frames.length };
}

/**
 * Moving on needs an answer on this frame (a worker cannot skip a frame by accident); going
 * back is always allowed.
 */
export function canGoNext(pos: number, frames: readonly number[], answers: Answers): boolean {
  const f = frames[pos];
  return f !== undefined && answers.has(f) && pos < frames.length - 1;
}

export function clampPosition(pos: number, frames: readonly number[]): number {
  return Math.min(Math.max(0, Math.trunc(pos)), Math.max(0, frames.length - 1));
}

/** "Frame 12 of 180": the position within the segment, 1-based for people. */
export function positionLabel(pos: number, total: number): string {
  return `Frame ${pos + 1} of ${total}`;
}

/** Whether submitting is possible now, and if not, why (shown next to the button). */
export function submitBlocker(
  frames: readonly number[],
  answers: Answers,
  pendingSaves: number,
): string | null {
  const missing = frames.length - progressOf(frames, answers).answered;
  if (missing > 0) return missing === 1 ? "1 frame still needs an answer." : `${missing} frames still need an answer.`;
  if (pendingSaves > 0) return "Waiting for your answers to be saved…";
  return null;
}

/**
 * What the task covers, in words. "Part 1 of 40" read as a debt of 40 parts: say instead how many
 * frames this task has, which frames of the video they are, and that the other sections are
 * separate tasks.
 */
export function taskScope(assignment: Pick<Assignment, "frames" | "segment_index" | "segment_count">): string {
  const { frames, segment_index: i, segment_count: n } = assignment;
  if (n <= 1 || frames.length === 0) return `${String(frames.length)} frames of this point`;
  const lo = Math.min(...frames);
  const hi = Math.max(...frames);
  const others = n - 1;
  return `${String(frames.length)} frames of this point (video frames ${String(lo)}–${String(hi)}, section ${String(i + 1)} of ${String(n)}; the other ${others === 1 ? "section is a separate task" : `${String(others)} sections are separate tasks`} — you do only this one)`;
}

/** One point of one video: two tasks (sections) of the same track share it. */
export function pointKey(a: Assignment): string {
  return `${String(a.video.id)}:${String(a.query.frame)}:${String(a.query.x)}:${String(a.query.y)}`;
}

/**
 * How this task's point relates to the worker's task before it on this page: their first task,
 * a different point ("new"), or another section of the same point ("same"); `task` counts from 1.
 */
export function whichPoint(seen: readonly { id: number; point: string }[], id: number): { task: number; change: "first" | "new" | "same" } {
  const i = seen.findIndex((s) => s.id === id);
  if (i <= 0) return { task: 1, change: "first" };
  return { task: i + 1, change: seen[i - 1]?.point === seen[i]?.point ? "same" : "new" };
}
