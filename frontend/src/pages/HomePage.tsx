import { Navigate } from "react-router";
import { useCurrentSession } from "../hooks/useCurrentSession";
import { lastWorkPage } from "../phase1/memory";
import { AdminHome } from "./admin/AdminHome";
import { RefineHome } from "./refine/RefineHome";

export function HomePage() {
  const { user } = useCurrentSession();
  if (user.role === "admin") return <AdminHome />;
  if (user.role === "refiner") return <RefineHome />;
  // A crowd worker who left their task (the logo, a bookmark of /) goes back to it.
  const work = lastWorkPage();
  if (work) return <Navigate to={work} replace />;
  return (
    <div className="empty-state">
      <h1>Welcome, {user.display_name || user.username}</h1>
      <p className="muted">You have no tasks yet. They will appear here when an admin assigns them.</p>
    </div>
  );
}
