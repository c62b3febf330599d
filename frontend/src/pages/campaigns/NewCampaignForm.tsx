import { useState, type SubmitEvent } from "react";
import { useNavigate } from "react-router";
import { useCreateCampaign } from "../../api/campaignQueries";
import { useGoldVideos } from "../../api/goldQueries";
import type { CampaignCreate } from "../../api/campaignsApi";
import { useDatasetVideos, useDatasets } from "../../api/queries";
import type { Dataset } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { videoSummary } from "../../format";

/** Create a campaign: name, the videos (from every dataset), segments, k, lease, gold share and
 * the gold videos mixed in at that share. */
export function NewCampaignForm() {
  const datasets = useDatasets();
  const gold = useGoldVideos();
  const [goldIds, setGoldIds] = useState<Set<number>>(new Set());
  const create = useCreateCampaign();
  const navigate = useNavigate();
  const [name, setName] = useState("");
  const [videoIds, setVideoIds] = useState<Set<number>>(new Set());
  const [segmentLength, setSegmentLength] = useState("0");
  const [redundancy, setRedundancy] = useState("1");
  const [leaseMinutes, setLeaseMinutes] = useState("30");
  const [goldPercent, setGoldPercent] = useState("0");
  const [code, setCode] = useState("");
  const [redirect, setRedirect] = useState("");
  const [requireIds, setRequireIds] = useState(false);
  const [firstAnswerMinutes, setFirstAnswerMinutes] = useState("5");
  const [minSecondsPerFrame, setMinSecondsPerFrame] = useState("0");

  const goldDatasets = new Set((gold.data ?? []).map((g) => g.dataset_id));

  const toggle = (id: number, on: boolean) => {
    setVideoIds((prev) => {
      const next = new Set(prev);
      if (on) next.add(id);
      else next.delete(id);
      return next;
    });
    if (create.isError) create.reset();
  };

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const body: CampaignCreate = {
      name: name.trim(),
      video_ids: [...videoIds],
      segment_length: Number(segmentLength),
      redundancy: Number(redundancy),
      lease_seconds: Math.round(Number(leaseMinutes) * 60),
      gold_share: Number(goldPercent) / 100,
      gold_video_ids: [...goldIds],
      ...(code.trim() ? { completion_code: code.trim() } : {}),
      ...(redirect.trim() ? { redirect_url: redirect.trim() } : {}),
      require_platform_ids: requireIds,
      first_answer_seconds: Math.round(Number(firstAnswerMinutes) * 60),
      min_seconds_per_frame: Number(minSecondsPerFrame),
    };
    create.mutate(body, {
      onSuccess: (c) =>
        void navigate(`/campaigns/${String(c.id)}`, {
          state: {
            created: { tasks: c.tasks, tracks: c.tracks, skipped: c.skipped_tracks, goldTasks: c.gold_tasks, warnings: c.warnings },
          },
        }),
    });
  };

  return (
    <form className="card campaign-form" onSubmit={submit} aria-labelledby="new-campaign-title">
      <h2 id="new-campaign-title">New campaign</h2>
      <label className="field">
        <span>Name</span>
        <input value={name} onChange={(e) => setName(e.target.value)} required maxLength={128} placeholder="e.g. davis-phase1-batch1" />
      </label>

      <fieldset className="video-picker">
        <legend className="field-label">Videos</legend>
        {datasets.isPending && <Spinner label="Loading datasets" />}
        {datasets.isError && <ErrorNotice error={datasets.error} />}
        {datasets.data?.length === 0 && <p className="muted small">No datasets yet: ingest videos first.</p>}
        {datasets.data
          ?.filter((d) => !goldDatasets.has(Number(d.id)))
          .map((d) => (
            <DatasetVideos key={d.id} dataset={d} selected={videoIds} onToggle={toggle} />
          ))}
      </fieldset>

      <div className="c-form-grid">
        <label className="field">
          <span>Frames per segment</span>
          <input type="number" min={0} step={1} value={segmentLength} onChange={(e) => setSegmentLength(e.target.value)} required />
          <span className="c-hint">0 = the whole track in one segment</span>
        </label>
        <label className="field">
          <span>Workers per segment (k)</span>
          <input type="number" min={1} max={20} step={1} value={redundancy} onChange={(e) => setRedundancy(e.target.value)} required />
          <span className="c-hint">merged by consensus</span>
        </label>
        <label className="field">
          <span>Lease (minutes)</span>
          <input type="number" min={0.5} max={10080} step="any" value={leaseMinutes} onChange={(e) => setLeaseMinutes(e.target.value)} required />
          <span className="c-hint">unfinished work returns to the queue</span>
        </label>
        <label className="field">
          <span>Gold share (%)</span>
          <input type="number" min={0} max={100} step="any" value={goldPercent} onChange={(e) => setGoldPercent(e.target.value)} required />
          <span className="c-hint">synthetic videos mixed in</span>
        </label>
      </div>
      {(gold.data?.length ?? 0) > 0 && (
        <fieldset className="video-picker">
          <legend className="field-label">Gold videos (mixed in at the gold share)</legend>
          <div className="video-picker-dataset">
          <ul>
            {gold.data?.map((g) => (
              <li key={g.video_id}>
                <label>
                  <input
                    type="checkbox"
                    checked={goldIds.has(g.video_id)}
                    onChange={(e) => {
                      const on = e.target.checked;
                      setGoldIds((prev) => {
                        const next = new Set(prev);
                        if (on) next.add(g.video_id);
                        else next.delete(g.video_id);
                        return next;
                      });
                      if (create.isError) create.reset();
                    }}
                  />
                  {g.name} <span className="muted small">{g.dataset_name} · {videoSummary(g)} · {g.tracks} tracks</span>
                </label>
              </li>
            ))}
          </ul>
          </div>
        </fieldset>
      )}
      <fieldset className="c-crowd-rules">
        <legend className="field-label">Crowd rules</legend>
        <div className="c-form-grid">
          <label className="field">
            <span>First answer within (minutes)</span>
            <input
              type="number"
              min={0.5}
              max={10080}
              step="any"
              value={firstAnswerMinutes}
              onChange={(e) => setFirstAnswerMinutes(e.target.value)}
              required
            />
            <span className="c-hint">a segment nobody starts on returns to the queue</span>
          </label>
          <label className="field">
            <span>Minimum seconds per frame</span>
            <input
              type="number"
              min={0}
              max={3600}
              step="any"
              value={minSecondsPerFrame}
              onChange={(e) => setMinSecondsPerFrame(e.target.value)}
              required
            />
            <span className="c-hint">faster workers are flagged in the payment sheet; 0 = no check</span>
          </label>
        </div>
        <div className="field field-check">
          <label>
            <input type="checkbox" checked={requireIds} onChange={(e) => setRequireIds(e.target.checked)} />
            Require the platform&apos;s assignment and HIT / study ids
          </label>
          <span className="c-hint">
            MTurk&apos;s assignmentId and hitId, or Prolific&apos;s SESSION_ID and STUDY_ID: a link opened without them is
            refused, and every payment row names its assignment
          </span>
        </div>
      </fieldset>
      <label className="field">
        <span>Completion code (optional)</span>
        <input value={code} onChange={(e) => setCode(e.target.value)} maxLength={64} placeholder="generated when empty" />
      </label>
      <label className="field">
        <span>Redirect URL after submitting (optional)</span>
        <input type="url" value={redirect} onChange={(e) => setRedirect(e.target.value)} maxLength={1024} placeholder="https://app.prolific.com/submissions/complete?cc=…" />
      </label>
      {create.isError && <ErrorNotice error={create.error} />}
      <button type="submit" className="button button-primary" disabled={create.isPending || !name.trim() || videoIds.size === 0}>
        {create.isPending ? "Creating…" : `Create campaign${videoIds.size ? ` (${String(videoIds.size)} ${videoIds.size === 1 ? "video" : "videos"})` : ""}`}
      </button>
    </form>
  );
}

function DatasetVideos({
  dataset,
  selected,
  onToggle,
}: {
  dataset: Dataset;
  selected: ReadonlySet<number>;
  onToggle: (id: number, on: boolean) => void;
}) {
  const videos = useDatasetVideos(dataset.id);
  const list = videos.data ?? [];
  const ids = list.map((v) => Number(v.id));
  const all = ids.length > 0 && ids.every((id) => selected.has(id));
  return (
    <div className="video-picker-dataset" role="group" aria-label={dataset.name}>
      <label className="video-picker-all">
        <input
          type="checkbox"
          checked={all}
          disabled={ids.length === 0}
          onChange={(e) => {
            for (const id of ids) onToggle(id, e.target.checked);
          }}
        />
        <strong>{dataset.name}</strong> <span className="muted small">({dataset.video_count})</span>
      </label>
      {videos.isError && <ErrorNotice error={videos.error} />}
      <ul>
        {list.map((v) => (
          <li key={v.id}>
            <label>
              <input type="checkbox" checked={selected.has(Number(v.id))} onChange={(e) => onToggle(Number(v.id), e.target.checked)} />
              {v.name} <span className="muted small">{videoSummary(v)}</span>
            </label>
          </li>
        ))}
      </ul>
    </div>
  );
}
