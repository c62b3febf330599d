import { describe, expect, it } from "vitest";
import { UndoHistory } from "./history";

describe("UndoHistory", () => {
  it("undoes and redoes in order", () => {
    const h = new UndoHistory<string>();
    h.push("a");
    h.push("b");
    expect(h.undo()).toBe("b");
    expect(h.undo()).toBe("a");
    expect(h.undo()).toBeUndefined();
    expect(h.redo()).toBe("a");
    expect(h.redo()).toBe("b");
    expect(h.redo()).toBeUndefined();
  });

  it("forgets the redo stack on a new action", () => {
    const h = new UndoHistory<number>();
    h.push(1);
    h.push(2);
    h.undo();
    h.push(3);
    expect(h.canRedo).toBe(false);
    expect(h.undo()).toBe(3);
    expect(h.undo()).toBe(1);
  });

  it("keeps at most `limit` actions, dropping the oldest", () => {
    const h = new UndoHistory<number>(3);
    for (let i = 1; i <= 5; i++) h.push(i);
    expect(h.undoDepth).toBe(3);
    expect([h.undo(), h.undo(), h.undo(), h.undo()]).toEqual([5, 4, 3, undefined]);
  });

  it("reports what it can do", () => {
    const h = new UndoHistory<number>();
    expect([h.canUndo, h.canRedo]).toEqual([false, false]);
    h.push(1);
    expect([h.canUndo, h.canRedo]).toEqual([true, false]);
    h.undo();
    expect([h.canUndo, h.canRedo]).toEqual([false, true]);
    h.clear();
    expect([h.canUndo, h.canRedo]).toEqual([false, false]);
  });
});
