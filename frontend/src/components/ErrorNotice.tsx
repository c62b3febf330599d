import { errorMessage } from "../api/errors";

/** The server's error detail, announced to assistive technology. */
export function ErrorNotice({ error, title }: { error: unknown; title?: string }) {
  return (
    <div role="alert" className="notice notice-error">
      {title && <strong>{title} </strong>}
      {errorMessage(error)}
    </div>
  );
}
