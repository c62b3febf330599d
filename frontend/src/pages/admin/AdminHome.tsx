import { useDatasets } from "../../api/queries";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { DatasetSection } from "./DatasetSection";
import { NewDatasetForm } from "./NewDatasetForm";

export function AdminHome() {
  const datasets = useDatasets();
  return (
    <div className="admin-home">
      <div className="page-head">
        <div>
          <h1>Datasets</h1>
          <p className="muted">Ingest videos or frame folders, then open a video to browse its frames.</p>
        </div>
        <NewDatasetForm />
      </div>
      {datasets.isPending && <Spinner label="Loading datasets" />}
      {datasets.isError && <ErrorNotice error={datasets.error} />}
      {datasets.data?.length === 0 && (
        <div className="empty-state">
          <p>No datasets yet. Create one to upload videos into it.</p>
        </div>
      )}
      {datasets.data?.map((d) => <DatasetSection key={d.id} dataset={d} />)}
    </div>
  );
}
