import { useEffect } from "react";
import { Link, useLocation, useNavigate, useParams } from "react-router";
import { useDataset, useDeleteDataset, useRenameDataset } from "../../api/datasetQueries";
import { useDatasetVideos } from "../../api/queries";
import type { Dataset } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { DeleteControl, RenameControl } from "../../components/ManageControls";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { VideoList } from "../admin/VideoList";
import { ExportPanel } from "./ExportPanel";
import "./dataset.css";

/** `/datasets/:datasetId`: the dataset's videos and its export downloads (`#export` jumps there). */
export function DatasetPage() {
  const { datasetId = "" } = useParams();
  const dataset = useDataset(datasetId);
  if (dataset.isPending) return <Spinner label="Loading dataset" />;
  if (dataset.isError) return <ErrorNotice error={dataset.error} />;
  return <DatasetView key={String(dataset.data.id)} dataset={dataset.data} />;
}

export function Breadcrumb({ dataset, current }: { dataset: Dataset; current?: string }) {
  return (
    <nav className="breadcrumb" aria-label="Breadcrumb">
      <Link to="/">Datasets</Link> <span aria-hidden="true">/</span>{" "}
      {current ? (
        <>
          <Link to={`/datasets/${String(dataset.id)}`}>{dataset.name}</Link> <span aria-hidden="true">/</span>{" "}
          <span aria-current="page">{current}</span>
        </>
      ) : (
        <span aria-current="page">{dataset.name}</span>
      )}
    </nav>
  );
}

function DatasetView({ dataset }: { dataset: Dataset }) {
  const videos = useDatasetVideos(dataset.id);
  const { hash } = useLocation();
  const count = videos.data?.length ?? dataset.video_count;

  useEffect(() => {
    if (hash !== "#export") return;
    const panel = document.getElementById("export");
    panel?.scrollIntoView({ block: "start" });
    panel?.focus({ preventScroll: true });
  }, [hash]);

  return (
    <div className="dataset-page">
      <div className="page-head">
        <div>
          <Breadcrumb dataset={dataset} />
          <h1>{dataset.name}</h1>
          <p className="muted small">
            {count} {count === 1 ? "video" : "videos"} · created {formatDate(dataset.created_at)}
          </p>
        </div>
        <div className="page-actions">
          <Link className="button" to={`/datasets/${String(dataset.id)}/stats`}>
            Statistics
          </Link>
          <ManageDataset dataset={dataset} videos={count} />
        </div>
      </div>
      <div className="dataset-layout">
        <section className="card dataset-videos" aria-labelledby="dataset-videos-title">
          <h2 id="dataset-videos-title">Videos</h2>
          <VideoList dataset={dataset} />
        </section>
        <ExportPanel dataset={dataset} />
      </div>
    </div>
  );
}

function ManageDataset({ dataset, videos }: { dataset: Dataset; videos: number }) {
  const rename = useRenameDataset(dataset.id);
  const remove = useDeleteDataset(dataset.id);
  const navigate = useNavigate();
  return (
    <>
      <RenameControl
        what="dataset"
        name={dataset.name}
        pending={rename.isPending}
        error={rename.error}
        onReset={rename.reset}
        onRename={(name, done) => rename.mutate(name, { onSuccess: done })}
      />
      <DeleteControl
        what="dataset"
        consequence={`“${dataset.name}”, its ${String(videos)} ${videos === 1 ? "video" : "videos"} with their frames, queries and labels`}
        pending={remove.isPending}
        error={remove.error}
        onDelete={(force) => remove.mutate(force, { onSuccess: () => void navigate("/", { replace: true }) })}
      />
    </>
  );
}
