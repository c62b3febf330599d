import { useId } from "react";
import { Link, useParams, useSearchParams } from "react-router";
import { useDataset, useDatasetStats } from "../../api/datasetQueries";
import type { DatasetStats, RevisionPolicy, Unconfirmed } from "../../api/datasetsApi";
import type { Dataset } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { Breadcrumb } from "./DatasetPage";
import { DEFAULT_REVISION, isRevisionPolicy, optionOf, REVISIONS, UNCONFIRMED_HELP } from "./exportOptions";
import { BorSection, DisplacementSection, KindsSection, MotionSection, OverviewTable, VideosTable } from "./StatsSections";
import { plural } from "./statsFormat";
import "./dataset.css";

/** `/datasets/:datasetId/stats?revision=…`: the paper's dataset statistics with charts. */
export function StatsPage() {
  const { datasetId = "" } = useParams();
  const dataset = useDataset(datasetId);
  if (dataset.isPending) return <Spinner label="Loading dataset" />;
  if (dataset.isError) return <ErrorNotice error={dataset.error} />;
  return <StatsView key={String(dataset.data.id)} dataset={dataset.data} />;
}

function StatsView({ dataset }: { dataset: Dataset }) {
  const [params, setParams] = useSearchParams();
  const raw = params.get("revision");
  const revision: RevisionPolicy = isRevisionPolicy(raw) ? raw : DEFAULT_REVISION;
  const unconfirmed: Unconfirmed = params.get("unconfirmed") === "omit" ? "omit" : "keep";
  const stats = useDatasetStats(dataset.id, revision, unconfirmed);
  const selectId = useId();

  return (
    <div className="stats-page">
      <div className="page-head">
        <div>
          <Breadcrumb dataset={dataset} current="Statistics" />
          <h1>Statistics of {dataset.name}</h1>
          <p className="muted small">
            The ITTO paper&apos;s dataset tables (1, 2, 6 and 7), computed from the stored tracks and masks.
          </p>
        </div>
        <div className="page-actions">
          <div className="field-inline">
            <label htmlFor={selectId}>Revision per track</label>
            <select
              id={selectId}
              value={revision}
              onChange={(e) => {
                const next = new URLSearchParams(params);
                if (e.target.value === DEFAULT_REVISION) next.delete("revision");
                else next.set("revision", e.target.value);
                setParams(next, { replace: true });
              }}
            >
              {REVISIONS.map((r) => (
                <option key={r.value} value={r.value}>
                  {r.label}
                </option>
              ))}
            </select>
          </div>
          <label className="field-inline" title={UNCONFIRMED_HELP}>
            <input
              type="checkbox"
              checked={unconfirmed === "omit"}
              onChange={(e) => {
                const next = new URLSearchParams(params);
                if (e.target.checked) next.set("unconfirmed", "omit");
                else next.delete("unconfirmed");
                setParams(next, { replace: true });
              }}
            />
            Leave out unconfirmed assist proposals
          </label>
          <Link className="button" to={`/datasets/${String(dataset.id)}#export`}>
            Export
          </Link>
        </div>
      </div>
      {stats.isPending && <Spinner label="Computing statistics" />}
      {stats.isError && <ErrorNotice error={stats.error} />}
      {stats.data && <StatsBody stats={stats.data} revision={revision} />}
    </div>
  );
}

function StatsBody({ stats, revision }: { stats: DatasetStats; revision: RevisionPolicy }) {
  const { overall } = stats;
  const hasTracks = overall.num_tracks > 0;
  return (
    <div className="stats-body" aria-busy={false}>
      <p className="muted small">
        {plural(overall.num_tracks, "track")} of {plural(overall.num_videos, "video")} with{" "}
        <em>{optionOf(REVISIONS, revision).label.toLowerCase()}</em>
        {stats.skipped_tracks > 0 && <>; {plural(stats.skipped_tracks, "track")} skipped (no such revision)</>}.
      </p>
      <ProvenanceLine stats={stats} />
      {!hasTracks && <EmptyStats stats={stats} revision={revision} />}
      {overall.errors.length > 0 && (
        <ul className="warnings" aria-label="Problems">
          {overall.errors.map((e) => (
            <li key={e}>{e}</li>
          ))}
        </ul>
      )}
      <OverviewTable stats={stats} />
      <div className="stats-grid">
        {hasTracks && <MotionSection stats={stats} />}
        {hasTracks && <KindsSection stats={stats} />}
      </div>
      {hasTracks && <DisplacementSection stats={stats} />}
      <BorSection stats={stats} />
      {stats.videos.length > 0 && <VideosTable stats={stats} />}
    </div>
  );
}

/** Frames by provenance: a person's, an assist's proposal someone confirmed, or not yet. */
function ProvenanceLine({ stats }: { stats: DatasetStats }) {
  const { human, confirmed, unconfirmed } = stats.provenance_frames;
  if (confirmed + unconfirmed === 0) return null;
  return (
    <p className="small" aria-label="Frames by provenance">
      Frames: {plural(human, "human frame")}, {plural(confirmed, "confirmed assist proposal")},{" "}
      {plural(unconfirmed, "unconfirmed assist proposal")}
      {stats.unconfirmed === "omit" ? " (left out of the figures below: counted as not visible)." : "."}
    </p>
  );
}

/** Why there is nothing to chart yet, and how to get tracks with revisions. */
function EmptyStats({ stats, revision }: { stats: DatasetStats; revision: RevisionPolicy }) {
  const { overall } = stats;
  let body;
  if (overall.num_videos === 0) {
    body = (
      <p>
        This dataset has no videos yet. <Link to={`/datasets/${String(stats.dataset.id)}`}>Upload videos</Link>, sample
        query points on them, and label the tracks.
      </p>
    );
  } else if (stats.skipped_tracks === 0) {
    body = (
      <p>
        The videos have no query points yet, so there are no tracks to measure. Open a video and sample query points
        (every query point starts a track), then label the tracks.
      </p>
    );
  } else {
    body = (
      <>
        <p>
          None of the {plural(stats.skipped_tracks, "track")} has{" "}
          {revision === DEFAULT_REVISION || revision === "newest" ? "a revision" : `a phase-${revision.slice(-1)} revision`}{" "}
          yet. A track gets a revision when:
        </p>
        <ul>
          <li>crowd workers finish it in a phase-1 campaign (the consensus of their clicks is written on submit);</li>
          <li>a refiner submits it in phase 2 or 3;</li>
          <li>
            or it comes from an imported ITTO tree: <code>tracklabel import-itto ROOT</code>.
          </li>
        </ul>
        {revision !== DEFAULT_REVISION && revision !== "newest" && (
          <p>
            Or choose <Link to={{ search: "" }}>{optionOf(REVISIONS, DEFAULT_REVISION).label.toLowerCase()}</Link> to count revisions
            of every phase.
          </p>
        )}
      </>
    );
  }
  return (
    <section className="card empty-stats" aria-labelledby="empty-stats-title">
      <h2 id="empty-stats-title">No tracks to measure yet</h2>
      {body}
      {overall.bor && <p className="muted small">The object figures below come from the masks alone.</p>}
    </section>
  );
}
