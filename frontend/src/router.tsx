import { createBrowserRouter } from "react-router";
import { AppLayout } from "./components/AppLayout";
import { HomePage } from "./pages/HomePage";
import { LoginPage } from "./pages/LoginPage";
import { NotFoundPage } from "./pages/NotFoundPage";
import { VideoPage } from "./pages/VideoPage";
import { WorkerEntryPage } from "./pages/WorkerEntryPage";

export const routes = [
  { path: "/login", element: <LoginPage /> },
  { path: "/w/:token", element: <WorkerEntryPage /> },
  {
    element: <AppLayout />,
    children: [
      { index: true, element: <HomePage /> },
      { path: "videos/:videoId", element: <VideoPage /> },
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
