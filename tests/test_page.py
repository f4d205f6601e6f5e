"""The report page as a model (quadbound/page.py): rendered, changed by returning new pages, and
round-tripped through page.json with its figures referenced by file, never embedded."""

import base64
import json

import pytest

from quadbound.page import (
    PENDING,
    Block,
    Figure,
    Html,
    Page,
    Verdict,
    read_page,
    update_page,
)

PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="
)
PASSED = Verdict("passed in MuJoCo (30 strides): margins ok", True)
FAILED = Verdict("failed in MuJoCo: it fell; margins n/a", False)


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "pi_map.png").write_bytes(PNG)
    (tmp_path / "gait.gif").write_bytes(b"GIF89a" + PNG)
    return tmp_path


def _page() -> Page:
    return Page(
        title="quadbound design, 10 kg",
        heading="Optimal bounding quadruped of 10 kg",
        style="body{margin:0}",
        body=(
            Block("headline", (Html("<p class='headline' id='headline'>r = 28</p>"),)),
            Block("pi-map", (Html("<h2>Map</h2>"), Figure("pi_map.png", "Map", "the P.I."))),
            Block("gait", (Figure("gait.gif", "Gait", "two strides"),)),
        ),
        verdict_after="headline",
    )


def _box(text: str) -> str:
    start = text.index("id='verdict'")
    return text[text.rindex("<p", 0, start) : text.index("</p>", start)]


def test_page_json_round_trips(folder):
    """page.json gives back the page it was written from: body, verdict and sections."""
    page = _page().with_verdict(FAILED).with_section("mujoco", (Html("<h2>Run</h2>"),))
    page = page.with_section("mujoco3d", (Html("<h2>3-D</h2>"), Figure("gait.gif")))
    page.write(folder)
    assert read_page(folder) == page
    assert (folder / "index.html").read_text() == page.render(folder)


def test_a_fresh_page_waits_for_verify(folder):
    """A design's page shows the pending box after its headline, no verdict in the title or
    the h1, and no section."""
    text = _page().render(folder)
    box = _box(text)
    assert "class='verdict pending'" in box and PENDING in box
    assert text.index("id='headline'") < text.index("id='verdict'") < text.index("<h2>Map")
    assert "<title>quadbound design, 10 kg</title>" in text
    assert "<span class='title-verdict'></span></h1>" in text
    assert "<section" not in text and text.rstrip().endswith("</html>")


@pytest.mark.parametrize("verdict, word", [(PASSED, "passed"), (FAILED, "FAILED")])
def test_the_verdict_is_in_the_box_the_title_and_the_h1(folder, verdict, word):
    """The verdict draws the box (its summary, its class), the title's suffix and the h1's span;
    a later verdict replaces it everywhere (one suffix, not two)."""
    other = FAILED if verdict is PASSED else PASSED
    text = _page().with_verdict(other).with_verdict(verdict).render(folder)
    box = _box(text)
    assert f"class='verdict {'passed' if verdict.passed else 'failed'}'" in box
    assert verdict.summary in box and "href='#mujoco'" in box and PENDING not in text
    assert other.summary not in text
    assert f"<title>quadbound design, 10 kg ({word} in MuJoCo)</title>" in text
    assert f"<span class='title-verdict'>: {word} in MuJoCo</span></h1>" in text
    assert text.count(" in MuJoCo)</title>") == 1 and text.count("id='verdict'") == 1


def test_a_section_run_again_replaces_its_own_and_keeps_the_order(folder):
    """with_section replaces the section of its name; the sections stay in SECTIONS' order
    after the body, whichever was added first."""
    page = _page().with_section("mujoco3d", (Html("<p>3-D, first</p>"),))
    page = page.with_section("mujoco", (Html("<p>planar, first</p>"),))
    page = page.with_section("mujoco", (Html("<p>planar, second</p>"),))
    text = page.render(folder)
    assert [s.name for s in page.sections] == ["mujoco", "mujoco3d"]
    assert "planar, first" not in text and text.count("<section id='mujoco'>") == 1
    assert text.index("id='mujoco'>") < text.index("id='mujoco3d'>") < text.index("</body>")
    assert text.index("<h2>Map") < text.index("<section")
    with pytest.raises(ValueError, match="one of"):
        page.with_section("extra", ())


def test_figures_are_referenced_in_page_json_and_drawn_once(folder):
    """page.json names the figure files; index.html draws each as a data URI, once."""
    page = _page().with_section("mujoco", (Figure("pi_map.png"),))
    page.write(folder)
    stored = (folder / "page.json").read_text()
    assert "base64" not in stored and "data:image" not in stored
    assert json.loads(stored)["body"][1]["parts"][1] == {
        "figure": "pi_map.png",
        "title": "Map",
        "caption": "the P.I.",
    }
    text = (folder / "index.html").read_text()
    png = base64.b64encode(PNG).decode("ascii")
    assert text.count(f"data:image/png;base64,{png}'") == 2  # the body's and the section's
    assert text.count("data:image/gif;base64,") == 1
    assert "data-file='gait.gif'" in text and "<b>Gait.</b> two strides" in text
    (folder / "gait.gif").unlink()  # a figure gone from the folder is said, not a crash
    assert "The figure gait.gif is missing" in page.render(folder)


def test_a_folder_without_a_page_is_said_in_one_line(tmp_path):
    """update_page on a folder without page.json (or with an unreadable one) writes nothing
    and says why in one line."""
    why = update_page(tmp_path, lambda p: p.with_verdict(PASSED))
    assert why is not None and "\n" not in why
    assert why.startswith("the report page was not updated") and "page.json" in why
    assert not (tmp_path / "index.html").exists()
    (tmp_path / "page.json").write_text(json.dumps({"format": 99}))
    why = update_page(tmp_path, lambda p: p.with_verdict(PASSED))
    assert why is not None and "format 99" in why
    _page().write(tmp_path)
    assert update_page(tmp_path, lambda p: p.with_verdict(PASSED)) is None
    assert read_page(tmp_path).verdict == PASSED
