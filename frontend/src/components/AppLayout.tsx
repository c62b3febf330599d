import { Outlet } from "react-router";
import { useSession } from "../api/queries";
import { ErrorNotice } from "./ErrorNotice";
import { Header } from "./Header";
import { Spinner } from "./Spinner";
import { isUnauthorized } from "../api/queryClient";

/** Pages that need a session. A 401 is turned into a redirect by the query client's policy. */
export function AppLayout() {
  const session = useSession();
  if (session.isPending) {
    return (
      <div className="app">
        <Header user={null} />
        <main className="page">
          <Spinner label="Loading session" />
        </main>
      </div>
    );
  }
  if (session.isError) {
    return (
      <div className="app">
        <Header user={null} />
        <main className="page">
          {!isUnauthorized(session.error) && <ErrorNotice error={session.error} />}
        </main>
      </div>
    );
  }
  return (
    <div className="app">
      <Header user={session.data.user} />
      <main className="page">
        <Outlet context={session.data} />
      </main>
    </div>
  );
}
