"""verify on a design folder's page: its verdict and its section set on page.json's page and
index.html rendered again; a second run replaces the first; a folder without page.json keeps
verify.json and says, in one line, that the page was not updated."""

import html
import json

import pytest

from quadbound.machine import verdict as vd
from quadbound.machine.verify import verify
from quadbound.page import read_page

from .conftest import write_page


@pytest.mark.slow  # two runs with their figures (21 s); the run without a page is a default test
def test_verify_sets_its_verdict_and_section_on_the_page(design_dir):
    write_page(design_dir)
    first = verify(design_dir, 2)
    page = read_page(design_dir)
    assert page.verdict is not None and page.verdict.passed == first.passed
    assert [s.name for s in page.sections] == ["mujoco"]
    stored = (design_dir / "page.json").read_text()
    assert "base64" not in stored  # the run's figures are referenced by file
    files = [p["figure"] for p in json.loads(stored)["sections"][0]["parts"] if "figure" in p]
    assert "verify_apex.png" in files and all((design_dir / f).is_file() for f in files)
    text = (design_dir / "index.html").read_text()
    assert text.count("data:image/") == len(files) and "id='mujoco-checks'" in text
    # run again with other strides: one section, one title verdict, the second run's
    second = verify(design_dir, 3)
    text = (design_dir / "index.html").read_text()
    summaries = [html.escape(vd.summary_line(r.to_dict())) for r in (first, second)]
    assert summaries[0] != summaries[1] and read_page(design_dir).verdict.passed == second.passed
    assert summaries[1] in text and summaries[0] not in text
    assert text.count("<section id='mujoco'>") == 1 and text.count("id='verdict'") == 1
    assert text.count(" in MuJoCo)</title>") == 1
    assert not any("report page" in n for n in first.notes + second.notes)


def test_verify_without_a_page_writes_verify_json_and_says_so(design_dir):
    (design_dir / "index.html").write_text("<html><body><h1>an older report</h1></body></html>")
    result = verify(design_dir, 2)
    notes = [n for n in result.notes if "report page was not updated" in n]
    assert len(notes) == 1 and "page.json does not exist" in notes[0]
    assert json.loads((design_dir / "verify.json").read_text())["notes"] == result.notes
    assert (design_dir / "index.html").read_text().count("MuJoCo") == 0  # left as it was
