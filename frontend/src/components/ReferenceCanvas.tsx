import { useEffect, useRef } from "react";
import { imageBitmapLoader } from "../canvas/FrameCache";
import { ReferenceView, type ReferenceQuery } from "../canvas/ReferenceView";

/** The reference image (query frame, query point, box) at the main view's zoom. */
export function ReferenceCanvas({
  video,
  query,
  frameUrl,
  zoom,
  caption,
}: {
  video: { id: number; width: number; height: number };
  query: ReferenceQuery;
  frameUrl: (t: number) => string;
  zoom: number;
  caption: React.ReactNode;
}) {
  const canvas = useRef<HTMLCanvasElement>(null);
  const view = useRef<ReferenceView | null>(null);
  const url = useRef(frameUrl);
  const { id, width, height } = video;
  const { frame, x, y } = query;
  const bbox = query.bbox ? query.bbox.join(",") : "";
  useEffect(() => {
    if (!canvas.current) return;
    const v = new ReferenceView(
      canvas.current,
      { width, height },
      { frame, x, y, bbox: bbox ? bbox.split(",").map(Number) : null },
      imageBitmapLoader(url.current),
    );
    view.current = v;
    return () => {
      v.dispose();
      view.current = null;
    };
  }, [id, width, height, frame, x, y, bbox]);
  useEffect(() => {
    view.current?.follow(zoom);
  }, [zoom]);
  return (
    <figure className="reference">
      <figcaption>{caption}</figcaption>
      <div className="reference-stage" style={{ aspectRatio: `${String(width)} / ${String(height)}` }}>
        <canvas ref={canvas} className="reference-canvas" role="img" aria-label="Reference: the query frame with the query point" />
      </div>
    </figure>
  );
}
