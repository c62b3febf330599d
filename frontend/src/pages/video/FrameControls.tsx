import { useState, type SubmitEvent } from "react";
import { Icon } from "../../components/Icon";
import { describeAction, formatKey, keymap } from "../../keymap";

interface Props {
  frame: number;
  numFrames: number;
  counter: string;
  /** Frame index currently on the canvas (may lag `frame` while it loads). */
  drawn: number | null;
  onGo: (t: number) => void;
  onStep: (delta: number) => void;
}

export function FrameControls({ frame, numFrames, counter, drawn, onGo, onStep }: Props) {
  const last = Math.max(0, numFrames - 1);
  const [jump, setJump] = useState("");

  const submitJump = (e: SubmitEvent) => {
    e.preventDefault();
    const t = Number(jump);
    if (jump.trim() === "" || !Number.isFinite(t)) return;
    onGo(t);
    setJump("");
    // Back to the page so the shortcuts work again right away.
    (document.activeElement as HTMLElement | null)?.blur();
  };

  return (
    <div className="frame-controls">
      <div className="transport" role="group" aria-label="Frame navigation">
        <button type="button" className="button icon" onClick={() => onGo(0)} title={describeAction("video:first-frame")} aria-label="First frame">
          <Icon name="first" />
        </button>
        <button type="button" className="button icon" onClick={() => onStep(-5)} title={describeAction("video:back-5")} aria-label="5 frames back">
          −5
        </button>
        <button type="button" className="button icon" onClick={() => onStep(-1)} title={describeAction("video:prev-frame")} aria-label="Previous frame">
          <Icon name="prev" />
        </button>
        <button type="button" className="button icon" onClick={() => onStep(1)} title={describeAction("video:next-frame")} aria-label="Next frame">
          <Icon name="next" />
        </button>
        <button type="button" className="button icon" onClick={() => onStep(5)} title={describeAction("video:forward-5")} aria-label="5 frames forward">
          +5
        </button>
        <button type="button" className="button icon" onClick={() => onGo(last)} title={describeAction("video:last-frame")} aria-label="Last frame">
          <Icon name="last" />
        </button>
      </div>

      <input
        className="frame-slider"
        type="range"
        aria-label="Frame"
        min={0}
        max={last}
        step={1}
        value={frame}
        onChange={(e) => onGo(Number(e.target.value))}
      />

      <output className="frame-counter" aria-live="off" data-drawn={drawn ?? ""} title="0-based frame index / last index">
        {counter}
      </output>

      <form className="jump" onSubmit={submitJump}>
        <label className="field-inline">
          <span>Go to frame</span>
          <input
            type="number"
            inputMode="numeric"
            min={0}
            max={last}
            step={1}
            value={jump}
            placeholder={String(frame)}
            onChange={(e) => setJump(e.target.value)}
          />
        </label>
        <button type="submit" className="button">
          Go
        </button>
      </form>

      <p className="key-hint small">
        <kbd>{formatKey(keymap["video:prev-frame"].keys[0])}</kbd> / <kbd>{formatKey(keymap["video:next-frame"].keys[0])}</kbd>{" "}
        step · hold <kbd>Shift</kbd> for 5 · <kbd>{formatKey(keymap["video:first-frame"].keys[0])}</kbd> /{" "}
        <kbd>{formatKey(keymap["video:last-frame"].keys[0])}</kbd> ends · <kbd>{formatKey(keymap["app:help"].keys[0])}</kbd> all
        shortcuts
      </p>
    </div>
  );
}
