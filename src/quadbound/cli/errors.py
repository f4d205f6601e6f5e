"""The one error wrapper of every ``quadbound`` command: one-line errors and exit codes.

Exit codes: 0 done, 1 the work failed (a stride, a gait, a run: the reason is printed), 2 bad
input (one ``error: ...`` line on stderr, never a traceback), 130 interrupted. Anything else
the library raises (a KeyError, a plain ValueError, ...) is a bug and surfaces with its
traceback.
"""

from __future__ import annotations

import functools
import sys

import typer
from typer.core import TyperGroup

from ..errors import ParameterError

BAD_INPUT, FAILED, INTERRUPTED = 2, 1, 130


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
            sys.exit(FAILED)
        sys.exit(code if isinstance(code, int) else 0)


def fail(message: str, code: int = FAILED) -> typer.Exit:
    """Print ``message`` on stderr; the exit to raise (``raise fail(...)``)."""
    typer.echo(message, err=True)
    return typer.Exit(code)


def friendly(func):
    """Expected failures as one line: bad input (a ParameterError, a missing input file) exit 2,
    a failed run (RuntimeError, NotImplementedError, OSError) exit 1, Ctrl-C 130 (what a
    resumable run had stored is kept)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except typer.Exit:  # the command's own exit code (click's Exit is a RuntimeError)
            raise
        except (ParameterError, FileNotFoundError) as exc:
            raise fail(f"error: {exc}", BAD_INPUT) from None
        except (NotImplementedError, RuntimeError, OSError) as exc:
            raise fail(f"error: {exc}") from None
        except KeyboardInterrupt:
            message = "interrupted: what was stored is kept; run again to resume"
            raise fail(message, INTERRUPTED) from None

    return wrapper
