export function Spinner({ label = "Loading" }: { label?: string }) {
  return (
    <div className="spinner" role="status" aria-live="polite">
      <span className="spinner-dot" aria-hidden="true" />
      <span>{label}…</span>
    </div>
  );
}

/**
 * The router's HydrateFallback: shown while the code of a page that loads on demand arrives on
 * the first page load (without one, React Router warns on every staff page).
 */
export function PageLoading() {
  return <Spinner label="Loading the page" />;
}
