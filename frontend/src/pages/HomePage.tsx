import { useCurrentSession } from "../hooks/useCurrentSession";
import { AdminHome } from "./admin/AdminHome";
import { RefineHome } from "./refine/RefineHome";

export function HomePage() {
  const { user } = useCurrentSession();
  if (user.role === "admin") return <AdminHome />;
  if (user.role === "refiner") return <RefineHome />;
  return (
    <div className="empty-state">
      <h1>Welcome, {user.display_name || user.username}</h1>
      <p className="muted">You have no tasks yet. They will appear here when an admin assigns them.</p>
    </div>
  );
}
