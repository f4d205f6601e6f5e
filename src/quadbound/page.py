"""The design report page's marked regions: the MuJoCo verdict's summary box and title.

The design report (report/design_report.py) writes them empty ("not yet run in MuJoCo")
between these markers; ``quadbound verify`` (machine/verify.py) writes its verdict between
them. Both read this module, which sits below both layers.
"""

from __future__ import annotations

import html

VERDICT_START = "<!-- quadbound verdict: start -->"
VERDICT_END = "<!-- quadbound verdict: end -->"
TITLE_START = "<!-- quadbound title verdict: start -->"
TITLE_END = "<!-- quadbound title verdict: end -->"
PENDING = (
    "Not yet run in MuJoCo: <code>quadbound verify DIR</code> runs this robot and "
    "writes its verdict here."
)


def verdict_box(summary: str | None, passed: bool = False) -> str:
    """The summary box's verdict paragraph: the verdict's one-line ``summary`` (``None``: not
    yet run)."""
    if summary is None:
        body, cls = PENDING, "pending"
    else:
        cls = "passed" if passed else "failed"
        body = html.escape(summary) + ". <a href='#mujoco'>Run in MuJoCo</a>"
    return f"{VERDICT_START}<p class='verdict {cls}' id='verdict'>{body}</p>{VERDICT_END}"


def title_verdict(passed: bool | None) -> str:
    """The h1's verdict (``None``: empty until verify runs)."""
    text = {None: "", True: ": passed in MuJoCo", False: ": FAILED in MuJoCo"}[passed]
    return f"{TITLE_START}<span class='title-verdict'>{html.escape(text)}</span>{TITLE_END}"


def between(text: str, start: str, end: str, content: str) -> tuple[str, bool]:
    """``text`` with what lies between the markers ``start`` and ``end`` (markers included)
    replaced by ``content``, and whether the markers were found."""
    a = text.find(start)
    b = text.find(end, a + 1) if a >= 0 else -1
    if a < 0 or b < 0:
        return text, False
    return text[:a] + content + text[b + len(end) :], True


VERDICT_CSS = (
    "<style>.verdict{font-size:1.05em;padding:.6em 1em;border-left:4px solid #999;"
    "background:#f4f4f4}.verdict.passed{border-color:#2e8b57;background:#eef8f1}"
    ".verdict.failed{border-color:#c0392b;background:#fdf0ef}</style>"
)
