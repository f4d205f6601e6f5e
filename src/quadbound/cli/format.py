"""What the commands share to present themselves: the help (reflowed), numbers, JSON, files."""

from __future__ import annotations

import inspect
from pathlib import Path

import typer

from ..errors import ParameterError
from .errors import friendly

PLOT_SUFFIXES = (".png", ".pdf", ".svg")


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
