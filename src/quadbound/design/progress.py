"""Progress lines for a run without a terminal: what is being done, on stderr, every few seconds.

On a terminal the sweep draws a progress bar; piped or logged (``make run`` from a script, CI)
nothing would appear for the minute or two a cold start spends compiling. :class:`Heartbeat`
prints one line when a stage starts (``compiling kernels``, ``solving gaits 0/336``, ``sizing
drives``, ``writing the report``) and repeats the current stage with the elapsed time every
``interval`` seconds until the next one. It is a callable receiving a line, so it is also the
``progress`` of :func:`quadbound.report.write_report` (the design command turns the sweep's
records, :class:`quadbound.study.SweepProgress`, into its stages).
"""

from __future__ import annotations

import os
import sys
import threading
import time

INTERVAL = 5.0  # s between repeated lines (QUADBOUND_PROGRESS_INTERVAL overrides)

# held while a line is written and across fork(): a child never inherits it mid-write
_LOCK = threading.Lock()
if hasattr(os, "register_at_fork"):
    os.register_at_fork(
        before=_LOCK.acquire, after_in_parent=_LOCK.release, after_in_child=_LOCK.release
    )


def wanted(progress: bool | None) -> bool:
    """Heartbeat lines: ``--progress`` given, or neither flag and stderr is not a terminal (on
    a terminal the sweep's own bar shows instead); ``--no-progress`` is silent."""
    if progress is False:
        return False
    from rich.console import Console

    return not Console(stderr=True).is_terminal


class Heartbeat:
    """``with Heartbeat() as beat: beat.stage("compiling kernels"); ...``; ``beat(line)`` too."""

    def __init__(self, interval: float | None = None, prefix: str = "design"):
        if interval is None:
            interval = float(os.environ.get("QUADBOUND_PROGRESS_INTERVAL", INTERVAL))
        self.interval = max(float(interval), 0.05)
        self.prefix = prefix
        self.t0 = time.perf_counter()
        self.current = ""
        self._since = self._last = self.t0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def _write(self, text: str) -> None:
        self._last = time.perf_counter()
        elapsed = self._last - self.t0
        with _LOCK:
            print(f"{self.prefix} [{elapsed:5.0f} s] {text}", file=sys.stderr, flush=True)

    def stage(self, text: str) -> None:
        """Start a stage: print it now and repeat it until the next one."""
        self.current, self._since = text, time.perf_counter()
        self._write(text)

    begin = stage  # the report announces each step with begin(), then reports its time

    def note(self, text: str) -> None:
        """A line printed once, the stage kept (repeated as before)."""
        self._write(text)

    def idle(self) -> None:
        """A stage ended and the next prints its own line: repeat nothing meanwhile."""
        self.current = ""

    def __call__(self, line: str) -> None:
        """A progress callable: a line starts a stage, or, from the report, ends a step that
        :meth:`begin` started ("report: ...": printed once, the stage kept)."""
        if line.startswith("report: "):
            self._write(line)
        else:
            self.stage(line)

    def _beat(self) -> None:
        """Repeat the current stage once ``interval`` has passed since the last line."""
        while True:
            idle = time.perf_counter() - self._last
            if self._stop.wait(max(self.interval - idle, 0.01)):
                return
            now = time.perf_counter()
            if self.current and now - self._last >= self.interval * 0.999:
                self._write(f"{self.current} (still, {now - self._since:.0f} s)")

    def __enter__(self) -> Heartbeat:
        self._thread = threading.Thread(target=self._beat, name="quadbound-progress", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
