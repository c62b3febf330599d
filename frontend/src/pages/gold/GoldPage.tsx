import { useRef, useState, type SubmitEvent } from "react";
import { Link } from "react-router";
import type { UploadProgress } from "../../api/client";
import { useGoldVideos, useImportGold } from "../../api/goldQueries";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatBytes, formatDate, videoSummary } from "../../format";
import { GoldNav } from "./GoldNav";

const ACCEPTED = ".npz,.pkl,.pickle,.zip";

const FORMAT_LABEL: Record<string, string> = {
  "kubric-npz": "Kubric .npz",
  "kubric-pickle": "Kubric pickle",
  cotracker: "CoTracker layout",
  synth: "tracklabel synth",
};

/** `/gold` — import Kubric gold videos (exact ground truth) and see what is there. */
export function GoldPage() {
  const videos = useGoldVideos();
  return (
    <div className="gold-page">
      <GoldNav />
      <div className="page-head">
        <div>
          <h1>Gold videos</h1>
          <p className="muted">
            Synthetic videos with exact ground-truth tracks. Campaigns and refinement queues mix them in at their gold
            share, and refiners are screened on them; nobody but admins sees their ground truth or which videos they are.
          </p>
        </div>
      </div>
      <div className="campaigns-layout">
        <section className="card campaigns-list" aria-labelledby="gold-list-title">
          <h2 id="gold-list-title">Imported</h2>
          {videos.isPending && <Spinner label="Loading gold videos" />}
          {videos.isError && <ErrorNotice error={videos.error} />}
          {videos.data?.length === 0 && <p className="muted">No gold videos yet. Import one with the form.</p>}
          {videos.data && videos.data.length > 0 && (
            <table className="c-table">
              <thead>
                <tr>
                  <th scope="col">Video</th>
                  <th scope="col">Dataset</th>
                  <th scope="col">Source</th>
                  <th scope="col">Size</th>
                  <th scope="col" className="num">Tracks</th>
                  <th scope="col">Imported</th>
                </tr>
              </thead>
              <tbody>
                {videos.data.map((v) => (
                  <tr key={v.video_id}>
                    <th scope="row">
                      <Link to={`/videos/${String(v.video_id)}`}>{v.name}</Link>
                    </th>
                    <td>
                      <Link to={`/datasets/${String(v.dataset_id)}/quality`}>{v.dataset_name}</Link>
                    </td>
                    <td>
                      {FORMAT_LABEL[v.source_format] ?? v.source_format} <span className="muted small">{v.source_name}</span>
                    </td>
                    <td className="small">{videoSummary(v)}</td>
                    <td className="num">{v.tracks}</td>
                    <td>{formatDate(v.created_at)}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          )}
        </section>
        <GoldImportForm />
      </div>
    </div>
  );
}

function GoldImportForm() {
  const [file, setFile] = useState<File | null>(null);
  const [dataset, setDataset] = useState("gold");
  const [size, setSize] = useState("");
  const [fps, setFps] = useState("");
  const [progress, setProgress] = useState<UploadProgress | null>(null);
  const inputRef = useRef<HTMLInputElement>(null);
  const importGold = useImportGold(setProgress);

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    if (!file) return;
    importGold.mutate(
      {
        file,
        dataset: dataset.trim(),
        ...(size.trim() ? { size: size.trim() } : {}),
        ...(fps.trim() ? { fps: Number(fps) } : {}),
      },
      {
        onSuccess: () => {
          setFile(null);
          if (inputRef.current) inputRef.current.value = "";
        },
        onSettled: () => setProgress(null),
      },
    );
  };
  const percent = progress?.fraction != null ? Math.round(progress.fraction * 100) : null;

  return (
    <form className="card campaign-form" onSubmit={submit} aria-labelledby="gold-import-title">
      <h2 id="gold-import-title">Import gold</h2>
      <label className="field">
        <span>File</span>
        <input
          ref={inputRef}
          type="file"
          accept={ACCEPTED}
          onChange={(e) => {
            setFile(e.target.files?.[0] ?? null);
            importGold.reset();
          }}
          disabled={importGold.isPending}
        />
        <span className="c-hint">
          A Kubric / MOVi .npz or pickle (query points (t, y, x)), or a .zip of a <code>tracklabel synth</code> folder or of
          CoTracker sequences (<code>seq/seq.npy</code> + <code>seq/frames/</code>).
        </span>
      </label>
      <label className="field">
        <span>Gold dataset</span>
        <input value={dataset} onChange={(e) => setDataset(e.target.value)} required maxLength={128} />
        <span className="c-hint">created if new; it holds gold videos only</span>
      </label>
      <div className="c-form-grid">
        <label className="field">
          <span>Fit to size (optional)</span>
          <input value={size} onChange={(e) => setSize(e.target.value)} placeholder="e.g. 854x480" pattern="\d+\s*[xX×]\s*\d+" />
          <span className="c-hint">the real videos&apos; size: a 256×256 video among 854×480 ones stands out</span>
        </label>
        <label className="field">
          <span>Frame rate (optional)</span>
          <input type="number" min={0.1} max={1000} step="any" value={fps} onChange={(e) => setFps(e.target.value)} placeholder="source's" />
        </label>
      </div>
      {importGold.isPending && (
        <div className="upload-progress">
          <progress aria-label="Upload progress" max={100} {...(percent !== null ? { value: percent } : {})} />
          <span className="small">
            {progress && progress.fraction !== null && progress.fraction >= 1
              ? "Importing on the server…"
              : progress && progress.total > 0
                ? `${formatBytes(progress.loaded)} of ${formatBytes(progress.total)}`
                : "Starting…"}
          </span>
        </div>
      )}
      {importGold.isError && <ErrorNotice error={importGold.error} title="Import failed:" />}
      {importGold.isSuccess && (
        <div role="status" className="notice notice-success">
          Imported into <strong>{importGold.data.dataset_name}</strong>:{" "}
          {importGold.data.videos.map((v) => `${v.name} (${String(v.tracks)} tracks)`).join(", ")}.
          {importGold.data.warnings.length > 0 && (
            <ul className="warnings" aria-label="Import warnings">
              {importGold.data.warnings.map((w) => (
                <li key={w}>{w}</li>
              ))}
            </ul>
          )}
        </div>
      )}
      <button type="submit" className="button button-primary" disabled={!file || !dataset.trim() || importGold.isPending}>
        {importGold.isPending ? "Importing…" : "Import"}
      </button>
    </form>
  );
}
