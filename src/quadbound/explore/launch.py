"""Run ``quadbound explore`` in a child process and wait until it serves (tests, benchmarks)."""

from __future__ import annotations

import os
import selectors
import shutil
import subprocess
import sys
import time
from pathlib import Path

READY = "serving http://"


def explore_executable() -> str:
    """The ``quadbound`` script beside this interpreter (else on PATH)."""
    script = Path(sys.executable).with_name("quadbound")
    return str(script) if script.exists() else (shutil.which("quadbound") or "quadbound")


def start_server(args: list[str], *, timeout: float = 180.0) -> tuple[subprocess.Popen, str]:
    """Start ``quadbound explore --no-show ARGS``; returns (process, url) once it listens.

    Raises RuntimeError with the server's output when it exits or is not up within ``timeout``.
    """
    cmd = [explore_executable(), "explore", "--no-show", *args]
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    stderr = proc.stderr
    assert stderr is not None  # stderr=PIPE
    lines: list[str] = []
    sel = selectors.DefaultSelector()
    sel.register(stderr, selectors.EVENT_READ)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not sel.select(timeout=0.5):
            if proc.poll() is not None:
                break
            continue
        line = stderr.readline()
        if not line and proc.poll() is not None:
            break
        lines.append(line)
        if READY in line:
            url = line[line.index("http://") :].split()[0]
            return proc, url
    stop_server(proc)
    raise RuntimeError(f"quadbound explore did not start ({' '.join(cmd)}): {''.join(lines)}")


def stop_server(proc: subprocess.Popen) -> None:
    """Stop the server started by ``start_server`` (its own process only)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
