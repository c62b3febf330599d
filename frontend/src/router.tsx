import { createBrowserRouter } from "react-router";
import { AppLayout } from "./components/AppLayout";
import { DatasetPage } from "./pages/dataset/DatasetPage";
import { StatsPage } from "./pages/dataset/StatsPage";
import { HomePage } from "./pages/HomePage";
import { LoginPage } from "./pages/LoginPage";
import { NotFoundPage } from "./pages/NotFoundPage";
import { VideoPage } from "./pages/VideoPage";
import { WorkerEntryPage } from "./pages/WorkerEntryPage";
import { CampaignPage } from "./pages/campaigns/CampaignPage";
import { CampaignsPage } from "./pages/campaigns/CampaignsPage";
import { CampaignEntryPage } from "./pages/phase1/CampaignEntryPage";
import { WorkPage } from "./pages/phase1/WorkPage";

export const routes = [
  { path: "/login", element: <LoginPage /> },
  { path: "/w/:token", element: <WorkerEntryPage /> },
  // Crowd workers: campaign link, then the labelling page (its own layout, works offline).
  { path: "/c/:token", element: <CampaignEntryPage /> },
  { path: "/work/:campaignId", element: <WorkPage /> },
  {
    element: <AppLayout />,
    children: [
      { index: true, element: <HomePage /> },
      { path: "videos/:videoId", element: <VideoPage /> },
      { path: "campaigns", element: <CampaignsPage /> },
      { path: "campaigns/:campaignId", element: <CampaignPage /> },
      { path: "datasets/:datasetId", element: <DatasetPage /> },
      { path: "datasets/:datasetId/stats", element: <StatsPage /> },
      { path: "*", element: <NotFoundPage /> },
    ],
  },
];

export function createAppRouter() {
  return createBrowserRouter(routes);
}

/** `/login?next=…`, remembering where to return after logging in. */
export function loginPathFor(current: string): string {
  return current && current !== "/" ? `/login?next=${encodeURIComponent(current)}` : "/login";
}

/** Only same-app paths are followed after login (no open redirect through `next`). */
export function safeNext(next: string | null): string {
  if (!next || !next.startsWith("/") || next.startsWith("//") || next.startsWith("/\\")) return "/";
  return next;
}
