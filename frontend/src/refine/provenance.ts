/**
 * Where each frame's position came from, while a refiner edits (backend tracks/provenance.py
 * stores the first three; the fourth lives only in the browser):
 *
 * - `human`: a person's (the phase-1 consensus, an earlier pass, or a hand edit now);
 * - `confirmed`: an assist proposal a person confirmed unchanged;
 * - `unconfirmed`: an assist proposal nobody confirmed yet (machine-made);
 * - `notFilled`: assist was asked for this frame and had no position to offer (the
 *   forward–backward check failed, or a hidden keyframe ends the span). The point stays what it
 *   was and is saved as human: the mark only tells the refiner to place it.
 *
 * Codes are small integers so the editor keeps one Uint8Array the canvas reads directly.
 */

export const PROVENANCE = { human: 0, confirmed: 1, unconfirmed: 2, notFilled: 3 } as const;
export type ProvenanceCode = (typeof PROVENANCE)[keyof typeof PROVENANCE];
export type ProvenanceName = keyof typeof PROVENANCE;

export const PROVENANCE_NAMES: readonly ProvenanceName[] = ["human", "confirmed", "unconfirmed", "notFilled"];

export function provenanceName(code: number | undefined): ProvenanceName {
  return PROVENANCE_NAMES[code ?? 0] ?? "human";
}

/** Provenance as the server and the draft carry it: frame lists (the rest is human). */
export interface ProvenanceLists {
  machine_frames: number[];
  confirmed_frames: number[];
  /** Browser-only: frames assist left unfilled (never sent). */
  not_filled?: number[];
}

export const NO_PROVENANCE: ProvenanceLists = { machine_frames: [], confirmed_frames: [], not_filled: [] };

/** Integers of a stored list (anything else, or no list at all, is read as none). */
export function frameList(v: unknown): number[] {
  return Array.isArray(v) ? v.filter((t): t is number => Number.isInteger(t)) : [];
}

/** One code per frame from the lists (frames outside [0, n) are ignored; unconfirmed wins a tie). */
export function provenanceCodes(n: number, lists: Partial<ProvenanceLists> | null | undefined): Uint8Array {
  const out = new Uint8Array(n);
  const put = (frames: readonly number[] | undefined, code: ProvenanceCode) => {
    for (const t of frames ?? []) if (Number.isInteger(t) && t >= 0 && t < n) out[t] = code;
  };
  put(lists?.not_filled, PROVENANCE.notFilled);
  put(lists?.confirmed_frames, PROVENANCE.confirmed);
  put(lists?.machine_frames, PROVENANCE.unconfirmed);
  return out;
}

/** The lists of per-frame codes (sorted). */
export function provenanceLists(codes: ArrayLike<number>): Required<ProvenanceLists> {
  const out: Required<ProvenanceLists> = { machine_frames: [], confirmed_frames: [], not_filled: [] };
  for (let t = 0; t < codes.length; t++) {
    const c = codes[t];
    if (c === PROVENANCE.unconfirmed) out.machine_frames.push(t);
    else if (c === PROVENANCE.confirmed) out.confirmed_frames.push(t);
    else if (c === PROVENANCE.notFilled) out.not_filled.push(t);
  }
  return out;
}

/**
 * The span assist fills for the cursor at frame t, between two keyframes (sorted, distinct):
 * the keyframe at or before t and the next one after it; on the last keyframe, the span that
 * ends there. Null when t has no keyframe on one side.
 */
export function spanAround(keyframes: readonly number[], t: number): { start: number; end: number } | null {
  let before = -1;
  let after = -1;
  for (const k of keyframes) {
    if (k <= t) before = k;
    else {
      after = k;
      break;
    }
  }
  if (before >= 0 && after >= 0) return { start: before, end: after };
  if (before === t) {
    // On the last keyframe: the span that ends at it.
    const prev = keyframes.filter((k) => k < t).pop();
    if (prev !== undefined) return { start: prev, end: t };
  }
  return null;
}
