import { useState, type SubmitEvent } from "react";
import { useCreateDataset } from "../../api/queries";
import { ErrorNotice } from "../../components/ErrorNotice";

export function NewDatasetForm() {
  const [name, setName] = useState("");
  const create = useCreateDataset();

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    const trimmed = name.trim();
    if (!trimmed) return;
    // Clear the field once created, unless the admin has typed another name meanwhile.
    create.mutate(
      { name: trimmed },
      { onSuccess: () => setName((current) => (current.trim() === trimmed ? "" : current)) },
    );
  };

  return (
    <form className="new-dataset" onSubmit={submit} aria-label="New dataset">
      <label className="field-inline">
        <span>Dataset name</span>
        <input
          value={name}
          onChange={(e) => {
            setName(e.target.value);
            if (create.isError) create.reset();
          }}
          placeholder="e.g. davis-2017"
          required
          maxLength={200}
        />
      </label>
      <button type="submit" className="button button-primary" disabled={create.isPending || !name.trim()}>
        New dataset
      </button>
      {create.isError && <ErrorNotice error={create.error} />}
    </form>
  );
}
