import { QualityPage } from "./QualityPage";

/** The two routes of the gold quality page. */
export function CampaignQuality() {
  return <QualityPage scope="campaigns" />;
}

export function DatasetQuality() {
  return <QualityPage scope="datasets" />;
}
