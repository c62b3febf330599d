import { useRef, useState, type SubmitEvent } from "react";
import type { UploadProgress } from "../../api/client";
import { isNotCovering, type MissingFrames } from "../../api/queriesApi";
import { useImportMasks } from "../../api/queriesHooks";
import { ErrorNotice } from "../../components/ErrorNotice";
import { formatBytes } from "../../format";
import type { QueryTools } from "./useQueryTools";

/**
 * Upload a .zip of `<frame>.png` object masks (DAVIS / MOSE layout). A re-import that would
 * empty frames with objects is refused by the server; the admin then chooses to keep those
 * frames' masks or clear them, and the same file is sent again with that choice.
 */
export function MaskImport({ tools }: { tools: QueryTools }) {
  const [file, setFile] = useState<File | null>(null);
  const [progress, setProgress] = useState<UploadProgress | null>(null);
  const inputRef = useRef<HTMLInputElement>(null);
  const upload = useImportMasks(tools.video.id, setProgress);

  const send = (missingFrames?: MissingFrames) => {
    if (!file) return;
    setProgress({ loaded: 0, total: file.size, fraction: 0 });
    upload.mutate({ file, ...(missingFrames ? { missingFrames } : {}) }, {
      onSuccess: () => {
        setFile(null);
        if (inputRef.current) inputRef.current.value = "";
        tools.masksReplaced();
        tools.setLayers({ ...tools.layers, masks: true });
      },
      onSettled: () => setProgress(null),
    });
  };
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    send();
  };

  const percent = progress?.fraction != null ? Math.round(progress.fraction * 100) : null;
  const moving = upload.data?.objects.filter((o) => o.is_moving).length ?? 0;

  return (
    <section className="card workbench-card" aria-labelledby="masks-title">
      <h2 id="masks-title">Object masks</h2>
      <p className="muted small">
        A .zip of one PNG per frame named <code>&lt;frame&gt;.png</code> (0.png, 1.png, …), pixel value = object id,
        0 = background (DAVIS / MOSE / LVOS layout).{" "}
        {tools.hasMasks
          ? "Importing again replaces the current masks; if the zip lacks frames that have objects now, you choose whether they keep their masks."
          : ""}
      </p>
      <form onSubmit={submit} aria-label="Import masks">
        <div className="upload-row">
          <label htmlFor="mask-file" className="field-label">
            Masks (.zip)
          </label>
          <input
            id="mask-file"
            ref={inputRef}
            type="file"
            accept=".zip,application/zip"
            disabled={upload.isPending}
            onChange={(e) => {
              setFile(e.target.files?.[0] ?? null);
              upload.reset();
            }}
          />
          <button type="submit" className="button button-primary" disabled={!file || upload.isPending}>
            {upload.isPending ? "Importing…" : "Import masks"}
          </button>
        </div>
        {upload.isPending && (
          <div className="upload-progress">
            <progress aria-label="Mask upload progress" max={100} {...(percent !== null ? { value: percent } : {})} />
            <span className="small">
              {progress && progress.fraction !== null && progress.fraction >= 1
                ? "Checking and storing the masks…"
                : progress && progress.total > 0
                  ? `${formatBytes(progress.loaded)} of ${formatBytes(progress.total)}`
                  : "Starting…"}
            </span>
          </div>
        )}
      </form>
      {upload.isError && isNotCovering(upload.error) && (
        <div role="alert" className="notice notice-warning" aria-label="Masks would be lost">
          <p>
            <strong>Not imported yet:</strong> {upload.error.detail}
          </p>
          <div className="button-row">
            <button type="button" className="button button-primary" onClick={() => send("keep")}>
              Keep their current masks
            </button>
            <button type="button" className="button" onClick={() => send("clear")}>
              Clear them
            </button>
            <button type="button" className="button button-quiet" onClick={() => upload.reset()}>
              Cancel
            </button>
          </div>
        </div>
      )}
      {upload.isError && !isNotCovering(upload.error) && <ErrorNotice error={upload.error} title="Import failed:" />}
      {upload.isSuccess && (
        <div role="status" className="notice notice-success">
          Imported {upload.data.objects.length} {upload.data.objects.length === 1 ? "object" : "objects"} ({moving} moving) from{" "}
          {upload.data.frames_with_masks} mask frames
          {upload.data.frames_kept > 0 && `; ${String(upload.data.frames_kept)} other frames kept their masks`}
          {upload.data.frames_cleared > 0 && `; ${String(upload.data.frames_cleared)} other frames were cleared`}.
        </div>
      )}
    </section>
  );
}
