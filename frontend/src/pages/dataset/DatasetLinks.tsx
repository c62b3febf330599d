import { Link } from "react-router";
import "./dataset.css";

/** The dataset's own pages, for the admin home's dataset sections. */
export function DatasetLinks({ datasetId }: { datasetId: number | string }) {
  const base = `/datasets/${String(datasetId)}`;
  return (
    <nav className="dataset-links" aria-label="Dataset pages">
      <Link className="button button-small" to={base}>
        Open
      </Link>
      <Link className="button button-small" to={`${base}/stats`}>
        Statistics
      </Link>
      <Link className="button button-small" to={`${base}#export`}>
        Export
      </Link>
    </nav>
  );
}
