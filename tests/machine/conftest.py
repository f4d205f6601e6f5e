import json
import shutil
from pathlib import Path

import pytest

DESIGN10 = Path(__file__).with_name("design10.json")  # `quadbound design` defaults, trimmed


@pytest.fixture
def design_dir(tmp_path) -> Path:
    """A design folder holding the default 10 kg design's design.json (no report)."""
    folder = tmp_path / "design"
    folder.mkdir()
    shutil.copy(DESIGN10, folder / "design.json")
    return folder


@pytest.fixture
def sheet() -> dict:
    return json.loads(DESIGN10.read_text())
