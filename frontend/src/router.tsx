import { createBrowserRouter } from "react-router";
import { AppLayout } from "./components/AppLayout";
import { PageLoading } from "./components/Spinner";
import { LoginPage } from "./pages/LoginPage";
import { NotFoundPage } from "./pages/NotFoundPage";
import { WorkerEntryPage } from "./pages/WorkerEntryPage";
import { CampaignEntryPage } from "./pages/phase1/CampaignEntryPage";
import { WorkPage } from "./pages/phase1/WorkPage";

// The staff pages load on demand: a crowd worker's first visit downloads only the shell and the
// labelling page (which the phase-1 service worker caches for offline reloads).
const home = () => import("./pages/HomePage").then((m) => ({ Component: m.HomePage }));
const video = () => import("./pages/VideoPage").then((m) => ({ Component: m.VideoPage }));
const campaigns = () => import("./pages/campaigns/CampaignsPage").then((m) => ({ Component: m.CampaignsPage }));
const campaign = () => import("./pages/campaigns/CampaignPage").then((m) => ({ Component: m.CampaignPage }));
const dataset = () => import("./pages/dataset/DatasetPage").then((m) => ({ Component: m.DatasetPage }));
const accounts = () => import("./pages/accounts/AccountsPage").then((m) => ({ Component: m.AccountsPage }));
const refineHome = () => import("./pages/refine/RefineHome").then((m) => ({ Component: m.RefineHome }));
const player = () => import("./pages/refine/PlayerPage").then((m) => ({ Component: m.PlayerPage }));
const queues = () => import("./pages/refine/QueuesPage").then((m) => ({ Component: m.QueuesPage }));
const queue = () => import("./pages/refine/QueuePage").then((m) => ({ Component: m.QueuePage }));
const review = () => import("./pages/review/VideoReviewPage").then((m) => ({ Component: m.VideoReviewPage }));
const stats = () => import("./pages/dataset/StatsPage").then((m) => ({ Component: m.StatsPage }));
const goldVideos = () => import("./pages/gold/GoldPage").then((m) => ({ Component: m.GoldPage }));
const screenings = () => import("./pages/gold/ScreeningsPage").then((m) => ({ Component: m.ScreeningsPage }));
const campaignQuality = () => import("./pages/gold/QualityRoutes").then((m) => ({ Component: m.CampaignQuality }));
const datasetQuality = () => import("./pages/gold/QualityRoutes").then((m) => ({ Component: m.DatasetQuality }));

export const routes = [
  { path: "/login", element: <LoginPage /> },
  { path: "/w/:token", element: <WorkerEntryPage /> },
  // Crowd workers: campaign link, then the labelling page (its own layout, works offline).
  { path: "/c/:token", element: <CampaignEntryPage /> },
  { path: "/work/:campaignId", element: <WorkPage /> },
  // Refiners: the player has its own full-window layout (and works offline once opened).
  { path: "/refine/a/:leaseId", lazy: player, HydrateFallback: PageLoading },
  {
    element: <AppLayout />,
    HydrateFallback: PageLoading,
    children: [
      { index: true, lazy: home },
      { path: "videos/:videoId", lazy: video },
      { path: "campaigns", lazy: campaigns },
      { path: "campaigns/:campaignId", lazy: campaign },
      { path: "refine", lazy: refineHome },
      { path: "refine/queues", lazy: queues },
      { path: "refine/queues/:queueId", lazy: queue },
      { path: "videos/:videoId/review", lazy: review },
      { path: "datasets/:datasetId", lazy: dataset },
      { path: "datasets/:datasetId/stats", lazy: stats },
      { path: "gold", lazy: goldVideos },
      { path: "gold/screenings", lazy: screenings },
      { path: "campaigns/:campaignId/quality", lazy: campaignQuality },
      { path: "datasets/:datasetId/quality", lazy: datasetQuality },
      { path: "accounts", lazy: accounts },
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
