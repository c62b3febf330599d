import { memo } from "react";

/** The short how-to shown to crowd workers, with a drawn example (no training needed). */
export const Instructions = memo(function Instructions({
  open,
  onToggle,
  hasBox = true,
}: {
  open: boolean;
  onToggle?: () => void;
  /** The reference shows the object's dashed box (queries without a mask have none). */
  hasBox?: boolean;
}) {
  return (
    <section className={`instructions card${open ? "" : " instructions-closed"}`} aria-labelledby="instructions-title">
      <div className="instructions-head">
        <h2 id="instructions-title">How to do this task</h2>
        {onToggle && (
          <button
            type="button"
            className="button button-quiet"
            aria-expanded={open}
            // No focus from a mouse click: Enter must keep meaning "next frame" afterwards.
            onPointerDown={(e) => {
              e.preventDefault();
            }}
            onClick={onToggle}
          >
            {open ? "Hide instructions" : "Show instructions"}
          </button>
        )}
      </div>
      {open && (
        <div className="instructions-body">
          <ol className="instructions-steps">
            <li>
              <strong>Look at the reference</strong> on the left: the <span className="yellow-word">yellow arrow</span> points at
              one spot{hasBox ? " on an object (the object is inside the dashed box)" : ""}.
            </li>
            <li>
              <strong>Find the same spot</strong> in the frame on the right and <strong>click it</strong>. Click again to move
              your point. Scroll on the picture to zoom; the round magnifier shows single pixels.
            </li>
            <li>
              If the spot <strong>cannot be seen</strong> (covered by something, or out of the picture), press{" "}
              <strong>Hidden</strong> (or <kbd>H</kbd>).
            </li>
            <li>
              Press <strong>Next</strong> (or <kbd>Enter</kbd>) for the next frame. Every answer is saved at once, even if
              your connection drops. At the end, press <strong>Submit</strong> to get your completion code.
            </li>
          </ol>
          <ExampleFigure hasBox={hasBox} />
        </div>
      )}
    </section>
  );
});

/** Reference with the arrow, the same spot clicked in a later frame, and a hidden case. */
function ExampleFigure({ hasBox }: { hasBox: boolean }) {
  return (
    <figure className="instructions-example">
      <svg viewBox="0 0 480 130" role="img" aria-label="Example: the spot the arrow shows, clicked in another frame; when covered, press Hidden">
        <defs>
          <pattern id="ex-bg" width="12" height="12" patternUnits="userSpaceOnUse">
            <rect width="12" height="12" fill="#2b3a4a" />
            <circle cx="3" cy="3" r="1.2" fill="#3d5166" />
          </pattern>
        </defs>
        {/* reference */}
        <rect x="0" y="0" width="150" height="100" rx="4" fill="url(#ex-bg)" />
        <ellipse cx="62" cy="55" rx="30" ry="20" fill="#d9743f" />
        <circle cx="72" cy="48" r="4" fill="#f3d9b1" />
        {hasBox && <rect x="28" y="31" width="68" height="48" fill="none" stroke="#ffd400" strokeWidth="1.5" strokeDasharray="5 3" />}
        <line x1="116" y1="14" x2="80" y2="42" stroke="#000" strokeWidth="7" strokeLinecap="round" />
        <line x1="116" y1="14" x2="80" y2="42" stroke="#ffd400" strokeWidth="4" strokeLinecap="round" />
        <polygon points="76,46 90,44 80,33" fill="#ffd400" stroke="#000" strokeWidth="1" />
        {/* same spot, later frame */}
        <rect x="165" y="0" width="150" height="100" rx="4" fill="url(#ex-bg)" />
        <ellipse cx="258" cy="62" rx="30" ry="20" fill="#d9743f" transform="rotate(-15 258 62)" />
        <circle cx="270" cy="53" r="4" fill="#f3d9b1" />
        <circle cx="270" cy="53" r="8" fill="none" stroke="#00e0ff" strokeWidth="2" />
        {/* hidden */}
        <rect x="330" y="0" width="150" height="100" rx="4" fill="url(#ex-bg)" />
        <ellipse cx="392" cy="58" rx="30" ry="20" fill="#d9743f" />
        <rect x="380" y="18" width="46" height="72" rx="3" fill="#7d8b99" />
        <text x="75" y="118" textAnchor="middle" className="ex-label">Reference</text>
        <text x="240" y="118" textAnchor="middle" className="ex-label">Click the same spot</text>
        <text x="405" y="118" textAnchor="middle" className="ex-label">Covered → Hidden</text>
      </svg>
    </figure>
  );
}
