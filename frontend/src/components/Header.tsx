import { Link, NavLink } from "react-router";
import { useLogout } from "../api/queries";
import type { User } from "../api/types";
import { lastWorkPage } from "../phase1/memory";

const ROLE_LABEL: Record<User["role"], string> = {
  admin: "Admin",
  refiner: "Refiner",
  worker: "Worker",
};

/**
 * `home`: where the logo leads. A crowd worker has no home page of their own: for them the logo
 * leads back to the task they were doing.
 */
export function Header({ user, home }: { user: User | null; home?: string }) {
  const logout = useLogout();
  const to = home ?? (user?.role === "worker" ? (lastWorkPage() ?? "/") : "/");
  return (
    <header className="app-header">
      <Link to={to} className="brand" aria-label={user?.role === "worker" ? "Tracklabel: back to your task" : "Tracklabel home"}>
        <img src="/favicon.svg" alt="" width={24} height={24} />
        <span>Tracklabel</span>
      </Link>
      {user?.role === "admin" && (
        <nav className="header-nav" aria-label="Main">
          <NavLink to="/" end>
            Datasets
          </NavLink>
          <NavLink to="/campaigns">Campaigns</NavLink>
          <NavLink to="/refine/queues">Refinement</NavLink>
          <NavLink to="/gold">Gold</NavLink>
          <NavLink to="/accounts">Accounts</NavLink>
        </nav>
      )}
      {user?.role === "refiner" && (
        <nav className="header-nav" aria-label="Main">
          <NavLink to="/" end>
            My work
          </NavLink>
        </nav>
      )}
      {user && (
        <div className="header-user">
          <span className="user-name">{user.display_name || user.username}</span>
          <span className={`role-badge role-${user.role}`}>{ROLE_LABEL[user.role]}</span>
          <button
            type="button"
            className="button button-quiet"
            disabled={logout.isPending}
            onClick={() => logout.mutate()}
          >
            Log out
          </button>
        </div>
      )}
    </header>
  );
}
