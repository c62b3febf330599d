"""The progress bar of every long command.

On a terminal it is rich's bar (redrawn in place, gone once the command is done). Where stderr
is no terminal (a log file, CI, a pipe) a bar cannot redraw, and rich would show nothing at
all: there a line ``what: done/total (elapsed)`` is printed at most every
``TRACKLABEL_PROGRESS_EVERY`` seconds (default 10; 0: on every step) instead.
"""

from __future__ import annotations

import os
import time
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)

EVERY_ENV = "TRACKLABEL_PROGRESS_EVERY"
DEFAULT_EVERY_S = 10.0


def progress_bar(console: Console, description: str = "{task.description}") -> Progress:
    """A bar on ``console``'s terminal, else a :class:`LineProgress` (same interface)."""
    if console.is_terminal and not console.is_dumb_terminal:
        return Progress(
            TextColumn(description),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=console,
            transient=True,
        )
    return LineProgress(console, every_seconds())


def every_seconds() -> float:
    try:
        every = float(os.environ.get(EVERY_ENV, DEFAULT_EVERY_S))
    except ValueError:
        return DEFAULT_EVERY_S
    return every if every >= 0 else DEFAULT_EVERY_S


class LineProgress(Progress):
    """A progress display for consoles that are no terminal: a plain line per task at most
    every ``every`` seconds (its first one ``every`` seconds after the task started)."""

    def __init__(self, console: Console, every: float) -> None:
        super().__init__(console=console, disable=True)
        self.every = every
        self._last: dict[TaskID, float] = {}

    def add_task(
        self,
        description: str,
        start: bool = True,
        total: float | None = 100.0,
        completed: int = 0,
        visible: bool = True,
        **fields: Any,
    ) -> TaskID:
        task = super().add_task(description, start, total, completed, visible, **fields)
        self._last[task] = time.monotonic()
        return task

    def update(
        self,
        task_id: TaskID,
        *,
        total: float | None = None,
        completed: float | None = None,
        advance: float | None = None,
        description: str | None = None,
        visible: bool | None = None,
        refresh: bool = False,
        **fields: Any,
    ) -> None:
        super().update(
            task_id,
            total=total,
            completed=completed,
            advance=advance,
            description=description,
            visible=visible,
            refresh=refresh,
            **fields,
        )
        self._report(task_id)

    def advance(self, task_id: TaskID, advance: float = 1) -> None:
        super().advance(task_id, advance)
        self._report(task_id)

    def _report(self, task_id: TaskID) -> None:
        now = time.monotonic()
        if now - self._last.get(task_id, now) < self.every:
            return
        self._last[task_id] = now
        task = next(t for t in self.tasks if t.id == task_id)
        done = f"{task.completed:g}" + (f"/{task.total:g}" if task.total is not None else "")
        elapsed = task.elapsed or 0.0
        self.console.print(
            f"{task.description}: {done} ({elapsed:.0f} s)", highlight=False, markup=False
        )
