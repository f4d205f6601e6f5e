"""The build script regenerates the shipped catalogue byte for byte from ../shared/data."""

from __future__ import annotations

import pytest

from quadbound.drive.build_catalogue import DEFAULT_RAW, build
from quadbound.drive.catalogue import DATA_DIR


@pytest.mark.skipif(not DEFAULT_RAW.exists(), reason="raw data folder not available")
def test_build_reproduces_shipped_files(tmp_path):
    summary = build(DEFAULT_RAW, tmp_path)
    assert summary["motors"] == 423 and summary["gearheads"] == 2159
    for name in ("motors.csv", "gearheads.csv", "actuators.csv", "bodies.csv",
                 "build_info.json", "PROVENANCE.md"):  # fmt: skip
        assert (tmp_path / name).read_bytes() == (DATA_DIR / name).read_bytes(), name
