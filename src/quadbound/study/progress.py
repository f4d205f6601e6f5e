"""A sweep's progress: SweepProgress records to a callable, a rich bar on a terminal, or
nothing (the engine's ``progress``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass


class _NoBar:
    def advance(self, points: int, failed: int) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class _RichBar:
    def __init__(self, total: int, done: int, label: str):
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.failed = 0
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("points"),
            TextColumn("[red]{task.fields[failed]} failed"),
            TimeElapsedColumn(),
            TextColumn("elapsed,"),
            TimeRemainingColumn(),
            TextColumn("left"),
            console=Console(stderr=True),
            transient=False,
        )
        self._task = self._progress.add_task(label, total=total, completed=done, failed=0)

    def advance(self, points: int, failed: int) -> None:
        self.failed += failed
        self._progress.update(self._task, advance=points, failed=self.failed)

    def __enter__(self):
        self._progress.start()
        return self

    def __exit__(self, *exc):
        self._progress.stop()
        return False


@dataclass(frozen=True)
class SweepProgress:
    """Where a sweep is: ``done`` of its ``total`` points, ``failed`` of them without a result
    (None as it starts, before any chunk of this run has finished); str() gives it as a line."""

    done: int
    total: int
    failed: int | None = None

    def __str__(self) -> str:
        failed = "" if self.failed is None else f" ({self.failed} failed)"
        return f"sweep {self.done}/{self.total} points{failed}"

    def to_dict(self) -> dict:
        return asdict(self)


class _LineBar(_NoBar):
    """Progress as SweepProgress records to a callable (no terminal needed): one as the sweep
    starts, one per finished chunk."""

    def __init__(self, total: int, done: int, say):
        self.total, self.done, self.failed, self.say = total, done, 0, say

    def advance(self, points: int, failed: int) -> None:
        self.done += points
        self.failed += failed
        self.say(SweepProgress(self.done, self.total, self.failed))

    def __enter__(self):
        self.say(SweepProgress(self.done, self.total))
        return self


def progress_bar(progress, total: int, done: int, store):
    """The bar of a sweep of ``total`` points, ``done`` of them before this run, into ``store``:
    ``progress`` a callable (SweepProgress records), None (a rich bar where stderr is a
    terminal), True or False."""
    if callable(progress):
        return _LineBar(total, done, progress)
    if progress is None:
        from rich.console import Console

        progress = Console(stderr=True).is_terminal
    if not progress:
        return _NoBar()
    label = f"sweep -> {store.name}" if store is not None else "sweep"
    return _RichBar(total, done, label)
