"""The MuJoCo verdict's place in the design report: the summary box and the title.

The design report writes them empty ("not yet run in MuJoCo") between these markers;
``quadbound verify`` (machine/verify.py) writes its verdict between them.
"""

from __future__ import annotations

import html

from ..machine.verdict import summary_line

VERDICT_START = "<!-- quadbound verdict: start -->"
VERDICT_END = "<!-- quadbound verdict: end -->"
TITLE_START = "<!-- quadbound title verdict: start -->"
TITLE_END = "<!-- quadbound title verdict: end -->"
PENDING = ("Not yet run in MuJoCo: <code>quadbound verify DIR</code> runs this robot and "
           "writes its verdict here.")  # fmt: skip


def verdict_box(result: dict | None) -> str:
    """The summary box's verdict paragraph (``None``: not yet run)."""
    if result is None:
        body, cls = PENDING, "pending"
    else:
        cls = "passed" if result["passed"] else "failed"
        body = html.escape(summary_line(result)) + ". <a href='#mujoco'>Run in MuJoCo</a>"
    return f"{VERDICT_START}<p class='verdict {cls}' id='verdict'>{body}</p>{VERDICT_END}"


def title_verdict(result: dict | None) -> str:
    """The h1's verdict (empty until verify runs)."""
    if result is None:
        text = ""
    else:
        text = ": passed in MuJoCo" if result["passed"] else ": FAILED in MuJoCo"
    return f"{TITLE_START}<span class='title-verdict'>{html.escape(text)}</span>{TITLE_END}"


def between(text: str, start: str, end: str, content: str) -> tuple[str, bool]:
    a = text.find(start)
    b = text.find(end, a + 1) if a >= 0 else -1
    if a < 0 or b < 0:
        return text, False
    return text[:a] + content + text[b + len(end) :], True


VERDICT_CSS = ("<style>.verdict{font-size:1.05em;padding:.6em 1em;border-left:4px solid #999;"
               "background:#f4f4f4}.verdict.passed{border-color:#2e8b57;background:#eef8f1}"
               ".verdict.failed{border-color:#c0392b;background:#fdf0ef}</style>")  # fmt: skip
