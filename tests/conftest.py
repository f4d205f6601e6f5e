"""Make the test-only reference implementation (tests/reference.py) importable from subfolders;
the fixtures several test folders share."""

import os
import sys
from pathlib import Path

if "DISPLAY" not in os.environ:  # as quadbound does, before any test module imports mujoco
    os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def small_design():
    """A design over a 4 x 3 shape grid (the report's and the explorer's tests read it)."""
    from quadbound.design import design

    return design(grid={"r": np.linspace(15, 30, 4), "p": np.linspace(0.4, 0.9, 3)})
