import { Link } from "react-router";
import { useCampaigns } from "../../api/campaignQueries";
import type { Campaign } from "../../api/campaignsApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { NewCampaignForm } from "./NewCampaignForm";
import { segmentLabel } from "./campaignFormat";
import { StatusBadge } from "./parts";

/** `/campaigns` — phase-1 crowd campaigns: the list and the form to start one. */
export function CampaignsPage() {
  const campaigns = useCampaigns();
  return (
    <div className="campaigns-page">
      <div className="page-head">
        <div>
          <h1>Campaigns</h1>
          <p className="muted">Phase 1: crowd workers click each track&apos;s point frame by frame, from a campaign link.</p>
        </div>
      </div>
      <div className="campaigns-layout">
        <section className="card campaigns-list" aria-labelledby="campaign-list-title">
          <h2 id="campaign-list-title">All campaigns</h2>
          {campaigns.isPending && <Spinner label="Loading campaigns" />}
          {campaigns.isError && <ErrorNotice error={campaigns.error} />}
          {campaigns.data?.length === 0 && <p className="muted">No campaigns yet. Create one with the form.</p>}
          {campaigns.data && campaigns.data.length > 0 && <CampaignTable campaigns={campaigns.data} />}
        </section>
        <NewCampaignForm />
      </div>
    </div>
  );
}

function CampaignTable({ campaigns }: { campaigns: Campaign[] }) {
  return (
    <table className="c-table">
      <thead>
        <tr>
          <th scope="col">Name</th>
          <th scope="col">Status</th>
          <th scope="col" className="num">Videos</th>
          <th scope="col">Segments</th>
          <th scope="col" className="num">k</th>
          <th scope="col">Created</th>
        </tr>
      </thead>
      <tbody>
        {[...campaigns].reverse().map((c) => (
          <tr key={c.id}>
            <th scope="row">
              <Link to={`/campaigns/${String(c.id)}`}>{c.name}</Link>
            </th>
            <td>
              <StatusBadge status={c.status} />
            </td>
            <td className="num">{c.video_ids.length}</td>
            <td>{segmentLabel(c.segment_length)}</td>
            <td className="num">{c.redundancy}</td>
            <td className="nowrap">{formatDate(c.created_at)}</td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}
