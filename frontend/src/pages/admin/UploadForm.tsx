import { useRef, useState, type SubmitEvent } from "react";
import type { UploadProgress } from "../../api/client";
import { useUploadVideo } from "../../api/queries";
import { ErrorNotice } from "../../components/ErrorNotice";
import { formatBytes } from "../../format";

/** Everything OpenCV decodes (PRODUCT.md §Ingest), plus a .zip of <int>.jpg|png frames. */
export const ACCEPTED_UPLOADS = "video/*,.mp4,.avi,.webm,.mov,.mkv,.zip,application/zip";

export function UploadForm({ datasetId, datasetName }: { datasetId: number | string; datasetName: string }) {
  const [file, setFile] = useState<File | null>(null);
  const [progress, setProgress] = useState<UploadProgress | null>(null);
  const inputRef = useRef<HTMLInputElement>(null);
  const upload = useUploadVideo(datasetId, setProgress);

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    if (!file) return;
    setProgress({ loaded: 0, total: file.size, fraction: 0 });
    upload.mutate(
      { file },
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
  const inputId = `upload-${String(datasetId)}`;

  return (
    <form className="upload-form" onSubmit={submit} aria-label={`Upload to ${datasetName}`}>
      <div className="upload-row">
        <label htmlFor={inputId} className="field-label">
          Video file
        </label>
        <input
          id={inputId}
          ref={inputRef}
          type="file"
          accept={ACCEPTED_UPLOADS}
          onChange={(e) => {
            setFile(e.target.files?.[0] ?? null);
            upload.reset();
          }}
          disabled={upload.isPending}
        />
        <button type="submit" className="button button-primary" disabled={!file || upload.isPending}>
          {upload.isPending ? "Uploading…" : "Upload"}
        </button>
      </div>
      <p className="muted small">Video files (mp4, avi, webm, mov, mkv) or a .zip of frames named 0.jpg, 1.jpg, …</p>
      {upload.isPending && (
        <div className="upload-progress">
          <progress
            aria-label="Upload progress"
            max={100}
            {...(percent !== null ? { value: percent } : {})}
          />
          <span className="small">
            {progress && progress.fraction !== null && progress.fraction >= 1
              ? "Processing on the server…"
              : progress && progress.total > 0
                ? `${formatBytes(progress.loaded)} of ${formatBytes(progress.total)}`
                : "Starting…"}
          </span>
        </div>
      )}
      {upload.isError && <ErrorNotice error={upload.error} title="Upload failed:" />}
      {upload.isSuccess && (
        <div role="status" className="notice notice-success">
          Added <strong>{upload.data.video.name}</strong> ({upload.data.video.num_frames} frames).
          {upload.data.warnings.length > 0 && (
            <ul className="warnings" aria-label="Upload warnings">
              {upload.data.warnings.map((w) => (
                <li key={w}>{w}</li>
              ))}
            </ul>
          )}
        </div>
      )}
    </form>
  );
}
