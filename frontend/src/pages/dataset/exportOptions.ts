import type { ExportFormat, RevisionPolicy, Unconfirmed } from "../../api/datasetsApi";

/** The choices of the export panel and the statistics page, with the words the UI shows. */

export interface Option<T extends string> {
  value: T;
  label: string;
  help: string;
}

export const FORMATS: Option<ExportFormat>[] = [
  {
    value: "itto",
    label: "ITTO layout (.zip)",
    help: "frames/, annotations/ (one [N, T, 4] .npy per query kind: gradient, random, background), the _tracks.json sidecar, metadata/ and masks/: what the ITTO loaders read.",
  },
  {
    value: "tapvid",
    label: "TAP-Vid pickle (.pkl)",
    help: "{video: {video, points, occluded, provenance}} with points normalised to [0, 1], as the TAP-Vid evaluation code opens it (it ignores provenance). Holds every frame as raw pixels, so it is large.",
  },
  {
    value: "csv",
    label: "CSV (.zip)",
    help: "One row per track and frame: video, track_id, kind, object_id, frame, x, y, visible, phase, revision_id, provenance; plus export.json.",
  },
];

export const DEFAULT_REVISION: RevisionPolicy = "accepted";

export const REVISIONS: Option<RevisionPolicy>[] = [
  {
    value: "accepted",
    label: "Accepted, else newest of phase 3, 2, 1",
    help: "The default. Per track: the revision a reviewer accepted; without one, the newest revision of the highest phase the track has (phase 3, else 2, else 1).",
  },
  { value: "newest", label: "Newest, any phase", help: "Per track: the most recent revision, whatever its phase." },
  { value: "phase1", label: "Phase 1 only", help: "The newest phase-1 (crowd consensus) revision; tracks without one are skipped." },
  { value: "phase2", label: "Phase 2 only", help: "The newest phase-2 (expert refinement) revision; tracks without one are skipped." },
  { value: "phase3", label: "Phase 3 only", help: "The newest phase-3 (second refinement) revision; tracks without one are skipped." },
];

export const UNCONFIRMED_HELP =
  "Frames a track assist proposed that no refiner confirmed: left out, they are not visible in the ITTO and TAP-Vid arrays, listed as unlabelled_frames in the sidecar, and have no CSV row.";

export function isRevisionPolicy(value: string | null): value is RevisionPolicy {
  return REVISIONS.some((r) => r.value === value);
}

export function optionOf<T extends string>(options: Option<T>[], value: T): Option<T> {
  const found = options.find((o) => o.value === value);
  if (!found) throw new Error(`unknown option ${value}`);
  return found;
}

/** POSIX shell quoting: bare when safe, else single quotes (a ' inside becomes '\''). */
export function shellQuote(word: string): string {
  if (word !== "" && /^[\w@%+=:,./-]+$/.test(word)) return word;
  return `'${word.replace(/'/g, `'\\''`)}'`;
}

/** What the CLI writes for each format: the ITTO folder, the .pkl, or the .csv (not zipped). */
export function cliOutput(datasetName: string, format: ExportFormat): string {
  const base = datasetName.replace(/[^\w.-]+/g, "_") || "dataset";
  return { itto: `${base}_itto`, tapvid: `${base}_tapvid.pkl`, csv: `${base}.csv` }[format];
}

/** The `tracklabel export` command that writes the same export on the server, without the browser. */
export function cliCommand(
  datasetName: string,
  format: ExportFormat,
  revision: RevisionPolicy,
  unconfirmed: Unconfirmed = "keep",
): string {
  const parts = ["tracklabel", "export", shellQuote(datasetName), shellQuote(cliOutput(datasetName, format))];
  parts.push("--format", format, "--revision", revision);
  if (unconfirmed !== "keep") parts.push("--unconfirmed", unconfirmed);
  return parts.join(" ");
}
