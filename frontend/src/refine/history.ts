/**
 * Undo / redo as a small pure class with a capped stack (STYLE rule 13). It stores whatever
 * an "edit" is for its owner (here: the frames an action changed, before and after) and knows
 * nothing of how to apply one.
 */
export class UndoHistory<E> {
  readonly limit: number;
  private done: E[] = [];
  private undone: E[] = [];

  constructor(limit = 1000) {
    this.limit = Math.max(1, limit);
  }

  /** A new action: it can be undone; whatever was undone before can no longer be redone. */
  push(edit: E): void {
    this.done.push(edit);
    if (this.done.length > this.limit) this.done.splice(0, this.done.length - this.limit);
    this.undone = [];
  }

  /** The action to revert, or undefined when there is nothing to undo. */
  undo(): E | undefined {
    const edit = this.done.pop();
    if (edit !== undefined) this.undone.push(edit);
    return edit;
  }

  /** The action to apply again, or undefined when there is nothing to redo. */
  redo(): E | undefined {
    const edit = this.undone.pop();
    if (edit !== undefined) this.done.push(edit);
    return edit;
  }

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  get undoDepth(): number {
    return this.done.length;
  }

  clear(): void {
    this.done = [];
    this.undone = [];
  }
}
