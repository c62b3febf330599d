import { useDatasetVideos } from "../../api/queries";
import type { Dataset } from "../../api/types";
import { formatDate } from "../../format";
import { DatasetLinks } from "../dataset/DatasetLinks";
import { VideoList } from "./VideoList";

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
      <VideoList dataset={dataset} />
    </section>
  );
}
