import { useId, type ReactNode } from "react";

/**
 * A term with its definition as a tooltip: shown on hover and on keyboard focus, and read out
 * as the term's description by screen readers. Without a definition it is the bare term.
 */
export function InfoTip({ children, text }: { children: ReactNode; text: string | undefined }) {
  const id = useId();
  if (!text) return <>{children}</>;
  return (
    <span className="term">
      <span className="term-label" tabIndex={0} aria-describedby={id}>
        {children}
      </span>
      <span role="tooltip" id={id} className="tooltip">
        {text}
      </span>
    </span>
  );
}
