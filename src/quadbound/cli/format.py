"""What the commands share to present themselves: the help (reflowed), numbers, JSON, files."""

from __future__ import annotations

import inspect
import os
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from ..errors import ParameterError
from .errors import friendly

PLOT_SUFFIXES = (".png", ".pdf", ".svg")


# the width of a command's output without a terminal (a pipe, a file): wide enough that rich
# neither cuts a table's cells ("crossed_l...") nor wraps its lines, as it does at its default 80
PIPE_WIDTH = 1000


def console(*, stderr: bool = False, **kwargs) -> Console:
    """The rich Console a command prints its tables on: a terminal's own width; without a
    terminal, unless COLUMNS or ``width`` says otherwise, PIPE_WIDTH, so that cells are whole."""
    out = Console(stderr=stderr, **kwargs)
    if not out.is_terminal and "width" not in kwargs and not os.environ.get("COLUMNS"):
        out = Console(stderr=stderr, width=PIPE_WIDTH, **kwargs)
    return out


def reflow(doc: str | None) -> str:
    """A docstring as help text: each paragraph on one line, for the terminal to wrap."""
    paragraphs = inspect.cleandoc(doc or "").split("\n\n")
    return "\n\n".join(" ".join(p.split()) for p in paragraphs if p.strip())


def add(group: typer.Typer, name: str, func) -> None:
    """Mount ``func`` as the command ``name`` of ``group``: its docstring reflowed as the help,
    its errors through the one wrapper (:func:`~quadbound.cli.errors.friendly`)."""
    group.command(name, help=reflow(func.__doc__))(friendly(func))


def fmt(value, digits: int = 4) -> str:
    """A number for a table: ``digits`` significant digits, ``-`` for None, 0 for |x| < 1e-9."""
    if value is None:
        return "-"
    return f"{0.0 if abs(value) < 1e-9 else value:.{digits}g}"


def columns_table(title: str, heads, *, left=(), **options) -> Table:
    """A rich Table (``title``, ``options``) with a column per head: left-justified where the head
    is in ``left``, right-justified otherwise."""
    table = Table(title=title, **options)
    for head in heads:
        table.add_column(head, justify="left" if head in left else "right")
    return table


def check_plot_path(option: str, path: Path | None) -> None:
    """Refuse a picture file whose name does not end with a suffix matplotlib writes."""
    if path is not None and path.suffix.lower() not in PLOT_SUFFIXES:
        raise ParameterError(
            f"{option} = '{path}' is invalid: it must end with {', '.join(PLOT_SUFFIXES)}"
        )


def save_figure(fig, path: Path, dpi: int = 120) -> None:
    """Write ``fig`` to ``path`` (its folder made); a path that cannot be written is bad input."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
    except OSError as exc:
        raise ParameterError(f"cannot write the picture: {exc}") from None
