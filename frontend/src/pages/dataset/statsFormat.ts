/**
 * Number formats of the statistics page. Fixed to English digits on purpose: these figures are
 * copied into papers next to the ITTO tables, which print 1,234.5 whatever the reader's locale.
 */

const formatters = new Map<number, Intl.NumberFormat>();

function formatter(digits: number): Intl.NumberFormat {
  let f = formatters.get(digits);
  if (!f) {
    f = new Intl.NumberFormat("en-US", { minimumFractionDigits: digits, maximumFractionDigits: digits });
    formatters.set(digits, f);
  }
  return f;
}

export const DASH = "–";

/** 1234.5 → "1,234.5"; null (no tracks) → "–". */
export function num(value: number | null | undefined, digits = 1): string {
  return value === null || value === undefined || !Number.isFinite(value) ? DASH : formatter(digits).format(value);
}

/** A 0–100 share: 33.333 → "33.3%". */
export function pct(value: number | null | undefined, digits = 1): string {
  const s = num(value, digits);
  return s === DASH ? s : `${s}%`;
}

export function int(value: number | null | undefined): string {
  return num(value, 0);
}

/** "3 tracks", "1 track" */
export function plural(n: number, one: string, many = `${one}s`): string {
  return `${int(n)} ${n === 1 ? one : many}`;
}
