"""The docs/ pages the code cites: every cited page and anchor exists, and no citation is left of
the team's former reading notes, a file outside the repository that a clone does not have."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("src", "tests", "benchmarks", "docs", "README.md")
TEXT = {".py", ".md", ".toml", ".txt", ".html", ".css", ".js", ".cfg", ".ini"}
SKIP_DIRS = {"__pycache__", ".venv", ".pytest_cache", ".ruff_cache"}

# docs/errata.md#E9, docs/conventions.md#stride, "docs/errata.md, E9" and "docs/errata.md, E9-E12"
CITATION = re.compile(r"docs/([\w-]+\.md)(?:#([\w-]+)|, (E\d+)(?:-(E\d+))?)?")
LINK = re.compile(r"\]\(([\w-]+\.md)(?:#([\w-]+))?\)")  # links between the pages of docs/
ANCHOR = re.compile(r'<a id="([\w-]+)"></a>')
OLD_NOTES = re.compile(r"\bNOTES\b|reading notes|shared/paper")


def _files(root: Path, skip: Path | None):
    for name in SCANNED:
        top = root / name
        paths = [top] if top.is_file() else sorted(top.rglob("*")) if top.is_dir() else []
        for path in paths:
            if not path.is_file() or path.suffix not in TEXT or path.resolve() == skip:
                continue
            if SKIP_DIRS.intersection(path.relative_to(root).parts):
                continue
            yield path


def anchors(root: Path) -> dict[str, set[str]]:
    """Anchors of each page of docs/, by file name."""
    return {p.name: set(ANCHOR.findall(p.read_text())) for p in (root / "docs").glob("*.md")}


def citations(root: Path, skip: Path | None = None) -> list[tuple[str, int, str, list[str]]]:
    """(file, line, page, anchors) of every citation of a docs/ page in the scanned tree."""
    found = []
    for path in _files(root, skip):
        rel = path.relative_to(root)
        in_docs = rel.parts[0] == "docs"
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for m in CITATION.finditer(line):
                found.append((str(rel), n, m.group(1), [a for a in m.groups()[1:] if a]))
            if in_docs:
                for m in LINK.finditer(line):
                    found.append((str(rel), n, m.group(1), [m.group(2)] if m.group(2) else []))
    return found


def problems(root: Path, skip: Path | None = None) -> list[str]:
    """Every citation of a missing page or anchor, and every citation of the old notes."""
    pages = anchors(root)
    out = []
    for rel, n, page, names in citations(root, skip):
        if page not in pages:
            out.append(f"{rel}:{n}: cites docs/{page}, which does not exist")
            continue
        out.extend(
            f"{rel}:{n}: cites docs/{page}#{a}, which has no such anchor"
            for a in names
            if a not in pages[page]
        )
    for path in _files(root, skip):
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if OLD_NOTES.search(line):
                out.append(f"{path.relative_to(root)}:{n}: cites the old notes: {line.strip()}")
    return out


# ------------------------------------------------------------------------------------------
def test_every_cited_page_and_anchor_exists_and_no_old_notes_are_cited():
    assert problems(ROOT, skip=Path(__file__).resolve()) == []


def test_the_code_does_cite_the_docs():
    cited = citations(ROOT, skip=Path(__file__).resolve())
    from_code = {rel for rel, _, _, names in cited if names and not rel.startswith("docs")}
    assert len(from_code) >= 10  # src/, tests/ and README.md cite conventions and errata
    assert any(rel == "README.md" for rel, *_ in cited)


def test_errata_are_numbered_in_order_without_gaps():
    text = (ROOT / "docs" / "errata.md").read_text()
    ids = ANCHOR.findall(text)
    numbers = [int(i[1:]) for i in ids if re.fullmatch(r"E\d+", i)]
    assert numbers == list(range(1, len(numbers) + 1)) and len(numbers) >= 15
    for k in numbers:  # each anchor heads its own section
        assert f'<a id="E{k}"></a>\n## E{k}. ' in text


def test_py_typed_ships_with_the_package():
    assert (ROOT / "src" / "quadbound" / "py.typed").is_file()


def test_the_check_fails_on_a_bad_citation(tmp_path):
    (tmp_path / "docs").mkdir()
    errata = '<a id="E1"></a>\n## E1. One\nsee [x](errata.md#E3)\n'
    (tmp_path / "docs" / "errata.md").write_text(errata)
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "a.py").write_text(
        '"""docs/errata.md#E1 fine; docs/errata.md#E2 no such anchor."""\n'
        "# docs/missing.md#E1: no such page; docs/errata.md, E1-E4: the range's end is missing\n"
        "x = 1  # the sign, NOTES item 5\n"
    )
    found = problems(tmp_path)
    assert found == [
        "src/a.py:1: cites docs/errata.md#E2, which has no such anchor",
        "src/a.py:2: cites docs/missing.md, which does not exist",
        "src/a.py:2: cites docs/errata.md#E4, which has no such anchor",
        "docs/errata.md:3: cites docs/errata.md#E3, which has no such anchor",
        "src/a.py:3: cites the old notes: x = 1  # the sign, NOTES item 5",
    ]
