import { describe, expect, it } from "vitest";
import { cliCommand, cliOutput, isRevisionPolicy, shellQuote } from "./exportOptions";
import { int, num, pct, plural } from "./statsFormat";

describe("shellQuote", () => {
  it.each([
    ["demo", "demo"],
    ["davis-2017/val.v2", "davis-2017/val.v2"],
    ["my dataset", "'my dataset'"],
    ["it's", "'it'\\''s'"],
    ["$(rm -rf ~)", "'$(rm -rf ~)'"],
    ["", "''"],
  ])("%s → %s", (word, quoted) => {
    expect(shellQuote(word)).toBe(quoted);
  });
});

describe("cliCommand", () => {
  it("names the output as the CLI writes it per format", () => {
    expect(cliOutput("demo", "itto")).toBe("demo_itto");
    expect(cliOutput("demo", "tapvid")).toBe("demo_tapvid.pkl");
    expect(cliOutput("demo", "csv")).toBe("demo.csv");
    expect(cliOutput("my set", "csv")).toBe("my_set.csv");
  });

  it("is the tracklabel export command with format and revision", () => {
    expect(cliCommand("demo", "itto", "accepted")).toBe(
      "tracklabel export demo demo_itto --format itto --revision accepted",
    );
    expect(cliCommand("my set", "tapvid", "phase2")).toBe(
      "tracklabel export 'my set' my_set_tapvid.pkl --format tapvid --revision phase2",
    );
  });
});

describe("isRevisionPolicy", () => {
  it("accepts the five policies only", () => {
    for (const p of ["accepted", "newest", "phase1", "phase2", "phase3"]) expect(isRevisionPolicy(p)).toBe(true);
    expect(isRevisionPolicy("phase4")).toBe(false);
    expect(isRevisionPolicy(null)).toBe(false);
  });
});

describe("stats formats", () => {
  it("prints figures as the paper's tables do, and – for no value", () => {
    expect(num(1234.56)).toBe("1,234.6");
    expect(num(0.0923716, 2)).toBe("0.09");
    expect(pct(33.333333)).toBe("33.3%");
    expect(pct(0)).toBe("0.0%");
    expect(pct(null)).toBe("–");
    expect(num(Number.NaN)).toBe("–");
    expect(int(24)).toBe("24");
    expect(plural(1, "track")).toBe("1 track");
    expect(plural(3, "track")).toBe("3 tracks");
  });
});
