import { Link } from "react-router";
import { mediaUrls } from "../../api/endpoints";
import type { Video } from "../../api/types";
import { videoSummary } from "../../format";

export function VideoCard({ video }: { video: Video }) {
  return (
    <Link to={`/videos/${String(video.id)}`} className="video-card">
      <div className="thumb">
        <img src={mediaUrls.thumbnail(video.id)} alt="" loading="lazy" decoding="async" />
      </div>
      <div className="video-card-body">
        <span className="video-name">{video.name}</span>
        <span className="video-meta">{videoSummary(video)}</span>
      </div>
    </Link>
  );
}
