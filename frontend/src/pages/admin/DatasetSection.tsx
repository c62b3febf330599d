import { useDatasetVideos } from "../../api/queries";
import type { Dataset } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { DatasetLinks } from "../dataset/DatasetLinks";
import { UploadForm } from "./UploadForm";
import { VideoCard } from "./VideoCard";

export function DatasetSection({ dataset }: { dataset: Dataset }) {
  const videos = useDatasetVideos(dataset.id);
  const headingId = `dataset-${String(dataset.id)}-title`;
  const count = videos.data?.length ?? dataset.video_count;
  return (
    <section className="dataset card" aria-labelledby={headingId}>
      <div className="dataset-head">
        <div>
          <h2 id={headingId}>{dataset.name}</h2>
          <p className="muted small">
            {count} {count === 1 ? "video" : "videos"} · created {formatDate(dataset.created_at)}
          </p>
        </div>
        <DatasetLinks datasetId={dataset.id} />
      </div>
      {videos.isPending && <Spinner label="Loading videos" />}
      {videos.isError && <ErrorNotice error={videos.error} />}
      {videos.data && videos.data.length > 0 && (
        <ul className="video-grid" aria-label={`Videos in ${dataset.name}`}>
          {videos.data.map((v) => (
            <li key={v.id}>
              <VideoCard video={v} />
            </li>
          ))}
        </ul>
      )}
      {videos.data?.length === 0 && <p className="muted">No videos in this dataset yet.</p>}
      <UploadForm datasetId={dataset.id} datasetName={dataset.name} />
    </section>
  );
}
