"""The design report's page as a model: a frozen :class:`Page` that renders DIR/index.html and
round-trips through DIR/page.json.

The design report (report/design_report.py) builds it; ``quadbound verify`` (machine/verify.py)
loads it from DIR, sets its verdict and its section, and renders index.html again. Both read
this module, which sits below both layers. Figures are referenced by their file in DIR and
drawn as data URIs when the page renders, so page.json holds no image and index.html holds
each once.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

PAGE_FILE = "page.json"
INDEX_FILE = "index.html"
FORMAT = 1  # page.json's layout
SECTIONS = ("mujoco", "mujoco3d")  # the sections added after the design's body, in this order
PENDING = (
    "Not yet run in MuJoCo: <code>quadbound verify DIR</code> runs this robot and "
    "writes its verdict here."
)
VERDICT_CSS = (
    ".verdict{font-size:1.05em;padding:.6em 1em;border-left:4px solid #999;"
    "background:#f4f4f4}.verdict.passed{border-color:#2e8b57;background:#eef8f1}"
    ".verdict.failed{border-color:#c0392b;background:#fdf0ef}"
)


@dataclass(frozen=True)
class Html:
    """A piece of the page as HTML."""

    text: str

    def render(self, folder: Path) -> str:
        return self.text

    def to_dict(self) -> dict:
        return {"html": self.text}


@dataclass(frozen=True)
class Figure:
    """An image file of the page's folder, drawn as a data URI when the page renders. ``title``
    and ``caption`` are plain text; without a title the caption is the file's name."""

    file: str
    title: str = ""
    caption: str = ""

    def to_dict(self) -> dict:
        return {"figure": self.file, "title": self.title, "caption": self.caption}

    def render(self, folder: Path) -> str:
        path = Path(folder) / self.file
        name = html.escape(self.file)
        if not path.is_file():
            return f"<p class='warning'>The figure {name} is missing from the folder.</p>"
        if not self.title:
            caption = name
        else:
            caption = (
                f"<b>{html.escape(self.title)}.</b> {html.escape(self.caption)} "
                f"<span class='small'>({name})</span>"
            )
        return (
            f"<figure><img src='{data_uri(path)}' alt='{html.escape(self.title or self.file)}' "
            f"data-file='{name}'><figcaption>{caption}</figcaption></figure>"
        )


Part = Html | Figure


def drawn_figures(folder: Path, files: Iterable[str]) -> tuple[Figure, ...]:
    """The Figures of those ``files`` that are in ``folder`` (captioned by their names)."""
    return tuple(Figure(f) for f in files if (Path(folder) / f).is_file())


def data_uri(path: Path) -> str:
    """The image file ``path`` (GIF, else PNG) as a data URI."""
    mime = "image/gif" if path.suffix.lower() == ".gif" else "image/png"
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


@dataclass(frozen=True)
class Block:
    """A named piece of the page: its parts in order."""

    name: str
    parts: tuple[Part, ...]

    def render(self, folder: Path) -> str:
        return "".join(p.render(folder) for p in self.parts)

    def to_dict(self) -> dict:
        return {"name": self.name, "parts": [p.to_dict() for p in self.parts]}


@dataclass(frozen=True)
class Verdict:
    """The MuJoCo verdict the page shows: verify's one-line summary and whether it passed."""

    summary: str
    passed: bool


@dataclass(frozen=True)
class Page:
    """The report page. ``title`` (the head's) and ``heading`` (the h1's) are plain text;
    ``style`` is the head's CSS; ``body`` the design's blocks in order. ``verdict`` (None: not
    yet run in MuJoCo) is drawn in the title, the h1 and the summary box, which follows the
    body block ``verdict_after`` ("": the h1). ``sections``: blocks added later, each named by
    one of SECTIONS and drawn in that order after the body as ``<section id=name>``."""

    title: str
    heading: str
    style: str
    body: tuple[Block, ...]
    verdict_after: str = ""
    verdict: Verdict | None = None
    sections: tuple[Block, ...] = ()

    def __post_init__(self):
        names = [b.name for b in self.body]
        if len(set(names)) != len(names):
            raise ValueError(f"the page's body blocks are not uniquely named: {names}")
        if self.verdict_after and self.verdict_after not in names:
            raise ValueError(f"verdict_after = {self.verdict_after!r} is no body block's name")
        order = [b.name for b in self.sections]
        if order != [s for s in SECTIONS if s in order]:
            raise ValueError(f"the page's sections {order} are not distinct names of {SECTIONS}")

    def with_verdict(self, verdict: Verdict | None) -> Page:
        """This page showing ``verdict``."""
        return replace(self, verdict=verdict)

    def with_section(self, name: str, parts: Iterable[Part]) -> Page:
        """This page with section ``name`` holding ``parts`` (an earlier one of that name
        replaced)."""
        if name not in SECTIONS:
            raise ValueError(f"section {name!r} is invalid: it must be one of {SECTIONS}")
        kept = {b.name: b for b in self.sections}
        kept[name] = Block(name, tuple(parts))
        return replace(self, sections=tuple(kept[s] for s in SECTIONS if s in kept))

    def with_block(self, block: Block) -> Page:
        """This page with its body block of ``block``'s name replaced by ``block``."""
        if block.name not in {b.name for b in self.body}:
            raise ValueError(f"the page has no body block {block.name!r}")
        return replace(self, body=tuple(block if b.name == block.name else b for b in self.body))

    def render(self, folder: Path) -> str:
        """index.html, the figures read from ``folder``."""
        body = [self._verdict_box()] if not self.verdict_after else []
        for b in self.body:
            body.append(b.render(folder))
            if b.name == self.verdict_after:
                body.append(self._verdict_box())
        body += [f"<section id='{s.name}'>{s.render(folder)}</section>" for s in self.sections]
        return "\n".join(
            [
                "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
                f"<title>{html.escape(self.title + self._title_suffix())}</title>"
                f"<style>{self.style}{VERDICT_CSS}</style></head><body>",
                f"<h1>{html.escape(self.heading)}{self._heading_verdict()}</h1>",
                *body,
                "</body></html>",
            ]
        )

    def _title_suffix(self) -> str:
        if self.verdict is None:
            return ""
        return f" ({'passed' if self.verdict.passed else 'FAILED'} in MuJoCo)"

    def _heading_verdict(self) -> str:
        text = {None: "", True: ": passed in MuJoCo", False: ": FAILED in MuJoCo"}[
            None if self.verdict is None else self.verdict.passed
        ]
        return f"<span class='title-verdict'>{text}</span>"

    def _verdict_box(self) -> str:
        v = self.verdict
        if v is None:
            body, cls = PENDING, "pending"
        else:
            cls = "passed" if v.passed else "failed"
            body = html.escape(v.summary) + ". <a href='#mujoco'>Run in MuJoCo</a>"
        return f"<p class='verdict {cls}' id='verdict'>{body}</p>"

    def to_dict(self) -> dict:
        """page.json: the page's fields, each block's parts as {"html": text} or
        {"figure": file, "title": ..., "caption": ...}."""
        return {
            "format": FORMAT,
            "title": self.title,
            "heading": self.heading,
            "style": self.style,
            "body": [b.to_dict() for b in self.body],
            "verdict_after": self.verdict_after,
            "verdict": None if self.verdict is None else asdict(self.verdict),
            "sections": [b.to_dict() for b in self.sections],
        }

    @classmethod
    def from_dict(cls, d: dict) -> Page:
        """The page of :meth:`to_dict`; ValueError where ``d`` is of another format."""
        if d.get("format") != FORMAT:
            raise ValueError(
                f"page.json is of format {d.get('format')}, this quadbound reads {FORMAT}"
            )
        verdict = d["verdict"]
        return cls(
            title=d["title"],
            heading=d["heading"],
            style=d["style"],
            body=tuple(_block_of(b) for b in d["body"]),
            verdict_after=d["verdict_after"],
            verdict=None if verdict is None else Verdict(verdict["summary"], verdict["passed"]),
            sections=tuple(_block_of(b) for b in d["sections"]),
        )

    def write(self, folder: Path) -> Path:
        """DIR/page.json and DIR/index.html; the latter's path."""
        folder = Path(folder)
        (folder / PAGE_FILE).write_text(json.dumps(self.to_dict(), indent=1), encoding="utf-8")
        index = folder / INDEX_FILE
        index.write_text(self.render(folder), encoding="utf-8")
        return index


def _block_of(d: dict) -> Block:
    parts = tuple(
        Html(p["html"]) if "html" in p else Figure(p["figure"], p["title"], p["caption"])
        for p in d["parts"]
    )
    return Block(d["name"], parts)


def read_page(folder: Path) -> Page:
    """DIR's page (page.json); FileNotFoundError without it, ValueError where it is unreadable."""
    path = Path(folder) / PAGE_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path} is not JSON ({exc})") from None
    try:
        return Page.from_dict(data)
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path} is not a page ({exc!r} missing or wrong)") from None


def update_page(folder: Path, change: Callable[[Page], Page]) -> str | None:
    """DIR's page changed by ``change``, written again (page.json, index.html). None, or the
    one line saying why the page was not updated (no page.json, or an unreadable one)."""
    try:
        page = read_page(folder)
    except FileNotFoundError:
        return (
            f"the report page was not updated: {Path(folder) / PAGE_FILE} does not exist (a "
            "design written by an older quadbound, or no report); `quadbound design` writes it"
        )
    except ValueError as exc:
        return f"the report page was not updated: {exc}"
    change(page).write(folder)
    return None
