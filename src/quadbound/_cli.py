"""What every ``quadbound`` command shares: one-line errors and exit codes.

Exit codes: 0 done, 1 the work failed (a stride, a gait, a run: the reason is printed), 2 bad
input (one ``error: ...`` line on stderr, never a traceback), 130 interrupted.
"""

from __future__ import annotations

import functools
import sys
from typing import Annotated

import typer
from typer.core import TyperGroup

from .errors import ParameterError


class OneLineErrors(TyperGroup):
    """Usage errors (unknown option, a value that is not a number, ...) as one line, exit 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except typer.TyperException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # the help has been printed
                sys.exit(exc.exit_code)
            ctx = getattr(exc, "ctx", None)
            hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            typer.echo(f"error: {exc.format_message()}{hint}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("Aborted!", err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)


def friendly(func):
    """Expected failures as one line: bad input (and a missing input file) exit 2, a failed
    run exit 1, Ctrl-C 130 (what a resumable run had stored is kept)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except typer.Exit:  # the command's own exit code (click's Exit is a RuntimeError)
            raise
        except (ParameterError, FileNotFoundError) as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from None
        except (NotImplementedError, RuntimeError, OSError) as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(1) from None
        except KeyboardInterrupt:
            typer.echo("interrupted: what was stored is kept; run again to resume", err=True)
            raise typer.Exit(130) from None

    return wrapper


# the loss options of the commands that take a lossy gait (size, design, drives fig12)
LOSSES_PANEL = "Losses (dimensionless)"
LegDamping = Annotated[
    float, typer.Option(help="viscous leg friction b*", rich_help_panel=LOSSES_PANEL)
]
Coulomb = Annotated[
    float, typer.Option(help="Coulomb leg friction f_c*", rich_help_panel=LOSSES_PANEL)
]
GroundStiffness = Annotated[
    float, typer.Option(help="ground relative stiffness r_g", rich_help_panel=LOSSES_PANEL)
]
GroundTimeConstant = Annotated[
    float, typer.Option(help="ground time constant tau_g* = b_g*/r_g", rich_help_panel=LOSSES_PANEL)
]
