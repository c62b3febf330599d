import { describe, expect, it } from "vitest";
import { isMturkPreview, mturkSubmission, mturkSubmitUrl, platformParams, workPath } from "./platform";

describe("platform parameters", () => {
  it("keeps the crowd platform's parameters and nothing else", () => {
    const q = new URLSearchParams("workerId=W1&assignmentId=A1&hitId=H1&turkSubmitTo=https%3A%2F%2Fworkersandbox.mturk.com&evil=1&PROLIFIC_PID=");
    expect(platformParams(q)).toEqual({
      workerId: "W1",
      assignmentId: "A1",
      hitId: "H1",
      turkSubmitTo: "https://workersandbox.mturk.com",
    });
    expect(isMturkPreview({ assignmentId: "ASSIGNMENT_ID_NOT_AVAILABLE" })).toBe(true);
    expect(workPath(3, { workerId: "W 1" })).toBe("/work/3?workerId=W+1");
    expect(workPath(3, {})).toBe("/work/3");
  });

  it.each([
    ["https://www.mturk.com", "https://www.mturk.com/mturk/externalSubmit"],
    ["https://workersandbox.mturk.com/", "https://workersandbox.mturk.com/mturk/externalSubmit"],
    ["http://www.mturk.com", null],
    ["https://mturk.com.evil.example", null],
    ["https://evil.example/?x=.mturk.com", null],
    ["not a url", null],
    [undefined, null],
  ])("turkSubmitTo %s → %s", (to, want) => {
    expect(mturkSubmitUrl(to)).toBe(want);
  });

  it("builds the externalSubmit form with the assignment id and the code", () => {
    expect(mturkSubmission({ assignmentId: "A1", turkSubmitTo: "https://www.mturk.com" }, "C0DE")).toEqual({
      action: "https://www.mturk.com/mturk/externalSubmit",
      fields: { assignmentId: "A1", completion_code: "C0DE" },
    });
    expect(mturkSubmission({ turkSubmitTo: "https://www.mturk.com" }, "C0DE")).toBeNull();
    expect(mturkSubmission({ assignmentId: "ASSIGNMENT_ID_NOT_AVAILABLE", turkSubmitTo: "https://www.mturk.com" }, "C")).toBeNull();
  });
});
