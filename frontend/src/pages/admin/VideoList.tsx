import { useDatasetVideos } from "../../api/queries";
import type { Dataset } from "../../api/types";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { UploadForm } from "./UploadForm";
import { VideoCard } from "./VideoCard";
/** A dataset's videos as cards, with the upload form under them. */
export function VideoList({ dataset }: { dataset: Dataset }) {
  const videos = useDatasetVideos(dataset.id);
  return (
    <>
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
    </>
  );
}
