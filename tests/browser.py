"""Headless Chromium through playwright for the browser tests (the report, the explorer)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

CHROMIUM = Path(os.environ.get("QUADBOUND_CHROMIUM", "/usr/bin/chromium"))  # Debian package
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def browser_or_skip():
    """Chromium through playwright; a missing piece fails under CI=true, else skips."""
    strict = os.environ.get("CI", "").lower() in ("1", "true", "yes")
    problem = None
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        problem = "playwright is not installed (uv sync --group dev)"
        sync_playwright = None
    if problem is None and not CHROMIUM.is_file():
        problem = f"{CHROMIUM} is missing (apt-get install chromium chromium-driver)"
    if problem:
        if strict:
            pytest.fail(f"CI=true: {problem}")
        pytest.skip(problem)
    return sync_playwright
