import { useState, type SubmitEvent } from "react";
import { useCreateStaff, useCreateWorker } from "../../api/userQueries";
import type { StaffRole } from "../../api/usersApi";
import { ErrorNotice } from "../../components/ErrorNotice";
import { CopyField } from "../campaigns/parts";

/** The minimum the server accepts (backend auth/passwords.py). */
const MIN_PASSWORD = 8;

/** A new refiner or admin: username, optional display name, role, first password. */
export function NewStaffForm() {
  const create = useCreateStaff();
  const [username, setUsername] = useState("");
  const [displayName, setDisplayName] = useState("");
  const [role, setRole] = useState<StaffRole>("refiner");
  const [password, setPassword] = useState("");
  const [created, setCreated] = useState<string | null>(null);

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    setCreated(null);
    const body = { username: username.trim(), password, role, ...(displayName.trim() ? { display_name: displayName.trim() } : {}) };
    create.mutate(body, {
      onSuccess: (a) => {
        setCreated(`${a.role === "admin" ? "Admin" : "Refiner"} ${a.username ?? a.display_name} can now log in.`);
        setUsername("");
        setDisplayName("");
        setPassword("");
      },
    });
  };

  return (
    <form className="card accounts-form" onSubmit={submit} aria-labelledby="new-staff-title">
      <h2 id="new-staff-title">New staff account</h2>
      <label className="field">
        <span>Username</span>
        <input value={username} onChange={(e) => setUsername(e.target.value)} required maxLength={64} autoComplete="off" pattern="[A-Za-z0-9_.@\-]+" title="letters, digits and _ . @ -" />
      </label>
      <label className="field">
        <span>Display name</span>
        <input value={displayName} onChange={(e) => setDisplayName(e.target.value)} maxLength={128} placeholder="optional" />
      </label>
      <label className="field">
        <span>Role</span>
        <select value={role} onChange={(e) => setRole(e.target.value as StaffRole)}>
          <option value="refiner">Refiner</option>
          <option value="admin">Admin</option>
        </select>
        <span className="field-hint">
          {role === "refiner" ? "refines tracks (phases 2 and 3)" : "everything, including datasets, campaigns and accounts"}
        </span>
      </label>
      <label className="field">
        <span>Password</span>
        <input
          type="password"
          value={password}
          onChange={(e) => setPassword(e.target.value)}
          required
          minLength={MIN_PASSWORD}
          maxLength={1024}
          autoComplete="new-password"
        />
        <span className="field-hint">at least {MIN_PASSWORD} characters; give it to the person safely</span>
      </label>
      <button type="submit" className="button button-primary" disabled={create.isPending}>
        {create.isPending ? "Creating…" : "Create account"}
      </button>
      {create.isError && <ErrorNotice error={create.error} />}
      {created && (
        <p className="notice notice-success" role="status">
          {created}
        </p>
      )}
    </form>
  );
}

/** A crowd worker with a personal link (for workers outside a crowd platform). */
export function NewWorkerForm() {
  const create = useCreateWorker();
  const [name, setName] = useState("");
  const [link, setLink] = useState<{ name: string; link: string } | null>(null);
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    create.mutate(name.trim(), {
      onSuccess: (w) => {
        setLink({ name: w.display_name, link: w.link });
        setName("");
      },
    });
  };
  return (
    <form className="card accounts-form" onSubmit={submit} aria-labelledby="new-worker-title">
      <h2 id="new-worker-title">New worker with a personal link</h2>
      <p className="muted small">For people outside a crowd platform. For one campaign, create the link on the campaign&apos;s page.</p>
      <label className="field">
        <span>Worker name</span>
        <input value={name} onChange={(e) => setName(e.target.value)} required maxLength={128} />
      </label>
      <button type="submit" className="button button-primary" disabled={create.isPending || !name.trim()}>
        Create worker
      </button>
      {create.isError && <ErrorNotice error={create.error} />}
      {link && <CopyField label={`Link for ${link.name}`} value={link.link} />}
    </form>
  );
}
