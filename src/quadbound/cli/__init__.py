"""The ``quadbound`` command line: one module a command group, mounted on ``app`` below.

Thin: parse the options (declared once, :mod:`.options`), call the library, print. Exit codes
(:mod:`.errors`): 0 done, 1 the work failed (the reason is printed), 2 bad input (one
``error: ...`` line on stderr, never a traceback), 130 interrupted.
"""

from __future__ import annotations

from typing import Annotated

import typer

from .errors import OneLineErrors

app = typer.Typer(
    name="quadbound",
    cls=OneLineErrors,
    help="Design electrically driven bounding quadrupeds from a planar template model.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool):
    if value:
        import quadbound

        typer.echo(f"quadbound {quadbound.__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="show the version"),
    ] = False,
):
    """Design electrically driven bounding quadrupeds from a planar template model."""


def _mount() -> None:
    """Every command and command group, in the order of the help: a new one is mounted here
    (a module under quadbound/cli/ with its command functions, added with ``add``)."""
    from . import control, design, drives, explore, family, gait, machine, simulate, size, study
    from .format import add

    for name, func in (
        ("simulate", simulate.simulate),
        ("gait", gait.gait),
        ("family", family.family),
        ("size", size.size),
        ("design", design.design),
        ("mjcf", machine.mjcf),
        ("urdf", machine.urdf),
        ("verify", machine.verify),
        ("control", control.control),
        ("sweep", study.sweep),
        ("plot", study.plot),
        ("explore", explore.explore),
    ):
        add(app, name, func)
    app.add_typer(study.study_group(), name="study")
    app.add_typer(drives.drives_group(), name="drives")


_mount()
