import { useEffect, useId, useRef, useState, type SubmitEvent } from "react";
import { useExportDownload, type ExportSaved } from "../../api/datasetQueries";
import type { ExportFormat, ExportProgress, RevisionPolicy, Unconfirmed } from "../../api/datasetsApi";
import type { Dataset } from "../../api/types";
import { ApiError } from "../../api/errors";
import { ErrorNotice } from "../../components/ErrorNotice";
import { formatBytes } from "../../format";
import { cliCommand, DEFAULT_REVISION, FORMATS, optionOf, REVISIONS, UNCONFIRMED_HELP } from "./exportOptions";
import { int, plural } from "./statsFormat";

const isAbort = (err: unknown) => err instanceof DOMException && err.name === "AbortError";
/** The server refused before writing (e.g. no track to export): not a failure of the export. */
const isConflict = (err: unknown) => err instanceof ApiError && err.status === 409;

export function ExportPanel({ dataset }: { dataset: Dataset }) {
  const [format, setFormat] = useState<ExportFormat>("itto");
  const [revision, setRevision] = useState<RevisionPolicy>(DEFAULT_REVISION);
  const [unconfirmed, setUnconfirmed] = useState<Unconfirmed>("keep");
  const [progress, setProgress] = useState<ExportProgress | null>(null);
  const controller = useRef<AbortController | null>(null);
  const download = useExportDownload(dataset.id, setProgress);
  const ids = { title: useId(), format: useId(), revision: useId(), unconfirmed: useId() };

  // Leaving the page stops the download (the server stops writing when the socket closes).
  useEffect(() => () => controller.current?.abort(), []);

  const start = (e: SubmitEvent) => {
    e.preventDefault();
    controller.current?.abort();
    const c = new AbortController();
    controller.current = c;
    setProgress(null);
    download.mutate({ format, revision, unconfirmed, signal: c.signal }, { onSettled: () => setProgress(null) });
  };

  const formatOption = optionOf(FORMATS, format);
  const revisionOption = optionOf(REVISIONS, revision);
  const cancelled = download.isError && isAbort(download.error);

  return (
    <section className="card export-panel" id="export" tabIndex={-1} aria-labelledby={ids.title}>
      <h2 id={ids.title}>Export</h2>
      <form onSubmit={start} aria-label="Export options" className="export-form">
        <div className="field">
          <label htmlFor={ids.format}>Format</label>
          <select
            id={ids.format}
            value={format}
            disabled={download.isPending}
            aria-describedby={`${ids.format}-help`}
            onChange={(e) => {
              setFormat(e.target.value as ExportFormat);
              download.reset();
            }}
          >
            {FORMATS.map((f) => (
              <option key={f.value} value={f.value}>
                {f.label}
              </option>
            ))}
          </select>
          <span id={`${ids.format}-help`} className="field-help">
            {formatOption.help}
          </span>
        </div>
        <div className="field">
          <label htmlFor={ids.revision}>Revision per track</label>
          <select
            id={ids.revision}
            value={revision}
            disabled={download.isPending}
            aria-describedby={`${ids.revision}-help`}
            onChange={(e) => {
              setRevision(e.target.value as RevisionPolicy);
              download.reset();
            }}
          >
            {REVISIONS.map((r) => (
              <option key={r.value} value={r.value}>
                {r.label}
              </option>
            ))}
          </select>
          <span id={`${ids.revision}-help`} className="field-help">
            {revisionOption.help}
          </span>
        </div>
        <div className="field field-check">
          <label>
            <input
              type="checkbox"
              checked={unconfirmed === "omit"}
              disabled={download.isPending}
              aria-describedby={`${ids.unconfirmed}-help`}
              onChange={(e) => {
                setUnconfirmed(e.target.checked ? "omit" : "keep");
                download.reset();
              }}
            />{" "}
            Leave out unconfirmed assist proposals
          </label>
          <span id={`${ids.unconfirmed}-help`} className="field-help">
            {UNCONFIRMED_HELP}
          </span>
        </div>
        <div className="export-actions">
          <button type="submit" className="button button-primary" disabled={download.isPending}>
            {download.isPending ? "Downloading…" : "Download"}
          </button>
          {download.isPending && (
            <button type="button" className="button" onClick={() => controller.current?.abort()}>
              Cancel
            </button>
          )}
        </div>
      </form>

      {download.isPending && <ProgressLine progress={progress} />}
      {download.isSuccess && <SavedLine saved={download.data} format={format} />}
      {cancelled && (
        <p role="status" className="muted small">
          Download cancelled; nothing was saved.
        </p>
      )}
      {download.isError && !cancelled && (
        <ErrorNotice error={download.error} title={isConflict(download.error) ? "Nothing exported:" : "Export failed:"} />
      )}

      <CliHint datasetName={dataset.name} format={format} revision={revision} unconfirmed={unconfirmed} />
    </section>
  );
}

function ProgressLine({ progress }: { progress: ExportProgress | null }) {
  const determinate = progress?.total != null && progress.total > 0;
  return (
    <div className="export-progress" role="status" aria-live="polite">
      <progress
        aria-label="Export progress"
        max={determinate ? progress.total ?? 1 : undefined}
        {...(determinate ? { value: progress.received } : {})}
      />
      <span className="small">
        {progress === null ? (
          "Preparing the export on the server…"
        ) : (
          <>
            <strong>{formatBytes(progress.received)}</strong>
            {determinate && progress.total !== null ? ` of ${formatBytes(progress.total)}` : " received"}
            {progress.tracks !== null && ` · ${plural(progress.tracks, "track")}`}
            {` · ${progress.filename}`}
          </>
        )}
      </span>
    </div>
  );
}

function SavedLine({ saved, format }: { saved: ExportSaved; format: ExportFormat }) {
  const { tracks, skipped } = saved;
  return (
    <div role="status" className="notice notice-success export-result">
      <div>
        Saved <strong>{saved.filename}</strong> ({formatBytes(saved.bytes)}).
      </div>
      {tracks !== null && (
        <div className="export-counts">
          {plural(tracks, "track")}, {skipped === null ? "?" : int(skipped)} skipped
        </div>
      )}
      {skipped !== null && skipped > 0 && (
        <div className="small">
          Skipped tracks have no revision for this policy
          {format === "tapvid" ? "." : "; export.json in the zip lists them."}
        </div>
      )}
    </div>
  );
}

function CliHint({
  datasetName,
  format,
  revision,
  unconfirmed,
}: {
  datasetName: string;
  format: ExportFormat;
  revision: RevisionPolicy;
  unconfirmed: Unconfirmed;
}) {
  const command = cliCommand(datasetName, format, revision, unconfirmed);
  // The command copied last: "Copied" goes away by itself when the choices change.
  const [copied, setCopied] = useState<string | null>(null);
  const canCopy = typeof navigator !== "undefined" && "clipboard" in navigator;
  return (
    <div className="cli-hint">
      <h3>Large datasets</h3>
      <p className="muted small">
        The browser holds the whole file in memory until it is saved. For big exports, run the same
        export on the server; it writes the ITTO folder (or the .pkl / .csv) directly:
      </p>
      <div className="cli-command">
        <code aria-label="Equivalent command">{command}</code>
        {canCopy && (
          <button
            type="button"
            className="button button-quiet"
            onClick={() => {
              void navigator.clipboard.writeText(command).then(() => setCopied(command));
            }}
          >
            {copied === command ? "Copied" : "Copy"}
          </button>
        )}
      </div>
    </div>
  );
}
