import { useState } from "react";
import { useAccounts, useUpdateAccount } from "../../api/userQueries";
import type { Account } from "../../api/usersApi";
import { ConfirmButton } from "../../components/ConfirmButton";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { formatDate } from "../../format";
import { useCurrentSession } from "../../hooks/useCurrentSession";
import { CopyField } from "../campaigns/parts";
import { NewStaffForm, NewWorkerForm } from "./AccountForms";
import "./accounts.css";

const STAFF = ["admin", "refiner"] as const;
const WORKERS = ["worker"] as const;
const PAGE = 50;

const ROLE_LABEL = { admin: "Admin", refiner: "Refiner", worker: "Worker" } as const;

/** `/accounts` — staff (admins, refiners) and crowd workers: create, disable, re-enable. */
export function AccountsPage() {
  return (
    <div className="accounts-page">
      <div className="page-head">
        <div>
          <h1>Accounts</h1>
          <p className="muted">
            Refiners and admins log in with a password; crowd workers enter through campaign links or personal links.
            Disabling an account signs it out everywhere at once.
          </p>
        </div>
      </div>
      <div className="accounts-layout">
        <div className="accounts-column">
          <StaffSection />
          <WorkerSection />
        </div>
        <div className="accounts-column">
          <NewStaffForm />
          <NewWorkerForm />
        </div>
      </div>
    </div>
  );
}

function StaffSection() {
  const staff = useAccounts({ roles: STAFF, limit: 500 });
  return (
    <section className="card accounts-section" aria-labelledby="staff-title">
      <h2 id="staff-title">Staff</h2>
      {staff.isPending && <Spinner label="Loading accounts" />}
      {staff.isError && <ErrorNotice error={staff.error} />}
      {staff.data && <AccountTable accounts={staff.data.items} kind="staff" label="Staff accounts" />}
    </section>
  );
}

function WorkerSection() {
  const [search, setSearch] = useState("");
  const [offset, setOffset] = useState(0);
  const workers = useAccounts({ roles: WORKERS, search, offset, limit: PAGE });
  const total = workers.data?.total ?? 0;
  return (
    <section className="card accounts-section" aria-labelledby="workers-title">
      <div className="accounts-section-head">
        <h2 id="workers-title">Crowd workers</h2>
        <label className="field-inline">
          <span>Search</span>
          <input
            type="search"
            value={search}
            placeholder="name or platform id"
            maxLength={128}
            onChange={(e) => {
              setSearch(e.target.value);
              setOffset(0);
            }}
          />
        </label>
      </div>
      {workers.isPending && <Spinner label="Loading workers" />}
      {workers.isError && <ErrorNotice error={workers.error} />}
      {workers.data && workers.data.items.length === 0 && (
        <p className="muted">{search.trim() ? "No worker matches." : "No crowd workers yet: they appear when they open a campaign link."}</p>
      )}
      {workers.data && workers.data.items.length > 0 && (
        <>
          <AccountTable accounts={workers.data.items} kind="workers" label="Crowd worker accounts" />
          <div className="pager">
            <span className="muted small">
              {offset + 1}–{Math.min(offset + PAGE, total)} of {total}
            </span>
            <button type="button" className="button button-small" disabled={offset === 0} onClick={() => setOffset(Math.max(0, offset - PAGE))}>
              Previous
            </button>
            <button type="button" className="button button-small" disabled={offset + PAGE >= total} onClick={() => setOffset(offset + PAGE)}>
              Next
            </button>
          </div>
        </>
      )}
    </section>
  );
}

function AccountTable({ accounts, kind, label }: { accounts: Account[]; kind: "staff" | "workers"; label: string }) {
  return (
    <div className="table-scroll">
      <table className="c-table" aria-label={label}>
        <thead>
          <tr>
            <th scope="col">Name</th>
            <th scope="col">{kind === "staff" ? "Username" : "Enters by"}</th>
            {kind === "staff" && <th scope="col">Role</th>}
            <th scope="col">Status</th>
            <th scope="col">Created</th>
            <th scope="col">
              <span className="visually-hidden">Actions</span>
            </th>
          </tr>
        </thead>
        <tbody>
          {accounts.map((a) => (
            <AccountRow key={a.id} account={a} kind={kind} />
          ))}
        </tbody>
      </table>
    </div>
  );
}

function AccountRow({ account: a, kind }: { account: Account; kind: "staff" | "workers" }) {
  const { user } = useCurrentSession();
  const update = useUpdateAccount();
  const [showLink, setShowLink] = useState(false);
  const self = String(user.id) === String(a.id);
  const name = a.display_name || a.username || `account ${String(a.id)}`;
  const setActive = (active: boolean) => update.mutate({ id: a.id, patch: { is_active: active } });
  return (
    <>
      <tr className={a.is_active ? undefined : "row-disabled"}>
        <th scope="row">
          {name}
          {self && <span className="muted small"> (you)</span>}
        </th>
        <td className="mono-cell">
          {kind === "staff" ? a.username : a.platform ? `${a.platform} · ${a.external_id ?? ""}` : "personal link"}
        </td>
        {kind === "staff" && <td>{ROLE_LABEL[a.role]}</td>}
        <td>
          <span className={`c-status ${a.is_active ? "c-status-active" : "c-status-disabled"}`}>{a.is_active ? "Active" : "Disabled"}</span>
        </td>
        <td className="nowrap">{formatDate(a.created_at)}</td>
        <td className="row-actions">
          {a.link && !a.platform && (
            <button type="button" className="button button-small" aria-expanded={showLink} aria-label={`${showLink ? "Hide" : "Show"} the link of ${name}`} onClick={() => setShowLink(!showLink)}>
              {showLink ? "Hide link" : "Link"}
            </button>
          )}
          {a.is_active ? (
            !self && (
              <ConfirmButton
                small
                label="Disable"
                ariaLabel={`Disable ${name}`}
                question="Sign out everywhere and block?"
                confirmLabel="Disable"
                disabled={update.isPending}
                onConfirm={() => setActive(false)}
              />
            )
          ) : (
            <button
              type="button"
              className="button button-small"
              aria-label={`Re-enable ${name}`}
              disabled={update.isPending}
              onClick={() => setActive(true)}
            >
              Re-enable
            </button>
          )}
        </td>
      </tr>
      {(showLink || update.isError) && (
        <tr className="row-detail">
          <td colSpan={kind === "staff" ? 6 : 5}>
            {update.isError && <ErrorNotice error={update.error} />}
            {showLink && a.link && <CopyField label={`Personal link of ${name}`} value={a.link} />}
          </td>
        </tr>
      )}
    </>
  );
}
