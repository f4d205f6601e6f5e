"""Command line of the parametric studies: ``sweep``, ``plot`` and ``study fig3 ... fig9``.

To be mounted by the main ``quadbound`` command::

    app.command("sweep")(sweep_command)
    app.command("plot")(plot_command)
    app.add_typer(study_app, name="study")

``app`` bundles the three for standalone use and tests. Thin: parse, call the library, print.
Exit codes: 0 done, 1 the run failed (one ``error: ...`` line), 2 bad input (one line, never a
traceback), 130 interrupted (the store keeps what was finished: run again to resume).
"""

from __future__ import annotations

import functools
import sys
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from typer.core import TyperGroup

from quadbound.errors import ParameterError

from .evaluate import DEFAULT_EVALUATOR
from .figures import FIGURES, StudyFigure
from .grid import parse_assignment, parse_fixed, parse_grid
from .parameters import PARAMETERS
from .plot import COST_VARIABLES

RUN = "Execution"


class _OneLineErrors(TyperGroup):
    """Usage errors (unknown option, missing value, ...) as one line on stderr, exit 2."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except typer.TyperException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":
                sys.exit(exc.exit_code)
            ctx = getattr(exc, "ctx", None)
            hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
            typer.echo(f"error: {exc.format_message()}{hint}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("Aborted!", err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)


def _friendly(func):
    """Expected failures as one line: bad input exit 2, a failed run exit 1, Ctrl-C 130."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except ParameterError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from None
        except (NotImplementedError, RuntimeError, OSError) as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(1) from None
        except KeyboardInterrupt:
            typer.echo("interrupted: finished chunks are stored; run again to resume", err=True)
            raise typer.Exit(130) from None

    return wrapper


def _console() -> Console:
    """Made per call (the terminal width is read when printing); long lines are not broken."""
    return Console(soft_wrap=True)


VaryOption = Annotated[
    list[str],
    typer.Option(
        "--vary",
        help="a varied parameter, NAME=START:STOP:COUNT (both ends included) or NAME=A,B,C; "
        "repeat for each dimension",
    ),
]
SetOption = Annotated[
    list[str] | None,
    typer.Option("--set", help="a fixed parameter, NAME=VALUE (others keep their defaults)"),
]
WorkersOption = Annotated[
    int | None,
    typer.Option(help="local worker processes (default: all cores; 1: in this process)",
                 rich_help_panel=RUN),
]  # fmt: skip
SchedulerOption = Annotated[
    str | None,
    typer.Option(help="a Dask scheduler address, tcp://HOST:PORT (instead of --workers)",
                 rich_help_panel=RUN),
]  # fmt: skip
EvaluatorOption = Annotated[
    str,
    typer.Option(help="the point evaluator, module:function", rich_help_panel=RUN),
]
ChunkOption = Annotated[
    int | None,
    typer.Option(help="points per chunk (default: from the grid size and the workers)",
                 rich_help_panel=RUN),
]  # fmt: skip
ProgressOption = Annotated[
    bool | None,
    typer.Option("--progress/--no-progress", help="progress bar (default: on a terminal)",
                 rich_help_panel=RUN),
]  # fmt: skip


def _run(grid, fixed, out: Path, evaluator, workers, scheduler, chunk_size, progress):
    from ._engine import run

    if out.suffix != ".zarr":
        raise ParameterError(f"--out = '{out}' is invalid: the store's name must end with .zarr")
    if workers is not None and scheduler is not None:
        raise ParameterError("give either --workers or --scheduler, not both")
    t0 = time.perf_counter()
    outcome = run(
        grid,
        fixed,
        evaluator=evaluator,
        store=out,
        scheduler=scheduler,
        workers=workers,
        chunk_size=chunk_size,
        progress=progress,
    )
    st, ds = outcome.stats, outcome.dataset
    failed = int((ds["status"] != 0).sum())
    dims = " x ".join(f"{n} {len(ds[n])}" for n in ds["status"].dims)
    stored = st.points_total - st.points_computed
    if not st.points_computed:
        work = "nothing to compute: all were in the store"
    else:
        work = f"computed {st.points_computed}" + (
            f" ({stored} were in the store)" if stored else ""
        )
        work += f" on {st.workers} worker{'s' if st.workers != 1 else ''} ({st.backend})"
    _console().print(
        f"{st.points_total} points ({dims}), {failed} without a gait; {work}; "
        f"{time.perf_counter() - t0:.1f} s; store: {out}"
    )
    return ds


@_friendly
def sweep_command(
    vary: VaryOption,
    out: Annotated[Path, typer.Option("--out", help="the Zarr store, FILE.zarr (resumable)")],
    set_: SetOption = None,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    evaluator: EvaluatorOption = DEFAULT_EVALUATOR,
    chunk_size: ChunkOption = None,
    progress: ProgressOption = None,
):
    """Sweep a grid of parameters into a Zarr store; running it again resumes.

    Parameters: r, p, j, apex_height, froude, pitch_rate, leg_damping, coulomb,
    ground_stiffness, ground_time_constant.
    """
    grid = parse_grid(vary)
    fixed = parse_fixed(set_ or [])
    _run(grid, fixed, out, evaluator, workers, scheduler, chunk_size, progress)


def _select(ds, specs):
    for text in specs:
        name, value = parse_assignment(text, option="--sel")
        if name not in ds.dims:
            raise ParameterError(f"--sel {name}: it is not a dimension of the store")
        x = PARAMETERS[name].check(value.strip(), what=f"--sel {name}")
        ds = ds.sel({name: x}, method="nearest")
    return ds


@_friendly
def plot_command(
    store: Annotated[Path, typer.Argument(help="a sweep's Zarr store")],
    var: Annotated[
        list[str] | None,
        typer.Option("--var", help="a variable to draw, one panel each (default: the costs)"),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="folder for the PNG (default: the store's)")
    ] = None,
    x: Annotated[str | None, typer.Option(help="horizontal parameter (default: last dim)")] = None,
    y: Annotated[str | None, typer.Option(help="vertical parameter (default: first dim)")] = None,
    sel: Annotated[
        list[str] | None,
        typer.Option("--sel", help="pick one value of a further dimension, NAME=VALUE"),
    ] = None,
    stars: Annotated[
        bool, typer.Option("--stars/--no-stars", help="mark the minima (row and global)")
    ] = True,
):
    """Draw a sweep's heatmaps (one panel per variable) into DIR/STORE-NAME.png."""
    from ._store import open_sweep
    from .plot import plot_study

    ds = _select(open_sweep(store), sel or [])
    fig = plot_study(ds, tuple(var) if var else COST_VARIABLES, x=x, y=y, stars=stars)
    folder = out if out is not None else store.parent
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{store.stem}.png"
    fig.savefig(path, dpi=110)
    _console().print(f"wrote {path}")


study_app = typer.Typer(
    help="The paper's parametric studies (section 7): sweep and draw figures 3 to 9.",
    no_args_is_help=True,
    add_completion=False,
)


@study_app.command("list")
@_friendly
def list_command():
    """Show the definitions of the study figures (varied pair, ranges, fixed values)."""
    console = _console()
    console.print("study figures (the fixed values are our choice: see quadbound/study/figures.py)")
    for f in FIGURES.values():
        axes = f"horizontal {f.x.spec}, vertical {f.y.spec}"
        if f.lines is not None:
            axes += f", one curve per {f.lines.spec}"
        fixed = ", ".join(f"{k}={v:g}" for k, v in f.fixed.items())
        console.print(f"[bold]{f.name}[/]  {f.caption}\n    {axes}\n    fixed: {fixed}")


def _figure_command(fig: StudyFigure):
    @_friendly
    def command(
        out: Annotated[Path, typer.Option("--out", help="folder for the store and the PNG")] = Path(
            "out/study"
        ),
        count: Annotated[
            int | None, typer.Option(help="points along each axis (default: the definition's)")
        ] = None,
        workers: WorkersOption = None,
        scheduler: SchedulerOption = None,
        evaluator: EvaluatorOption = DEFAULT_EVALUATOR,
        chunk_size: ChunkOption = None,
        progress: ProgressOption = None,
    ):
        grid = fig.grid(count)
        suffix = "" if count is None else f"-{count}"
        store = out / f"{fig.name}{suffix}.zarr"
        out.mkdir(parents=True, exist_ok=True)
        ds = _run(grid, fig.fixed, store, evaluator, workers, scheduler, chunk_size, progress)
        path = out / f"{fig.name}{suffix}.png"
        fig.plot(ds).savefig(path, dpi=110)
        _console().print(f"wrote {path}")

    command.__doc__ = (
        f"{fig.title}: sweep {', '.join(a.spec for a in (fig.lines, fig.y, fig.x) if a)} "
        f"with {', '.join(f'{k}={v:g}' for k, v in fig.fixed.items())}; store and PNG in --out."
    )
    return command


for _fig in FIGURES.values():
    study_app.command(_fig.name)(_figure_command(_fig))


app = typer.Typer(
    cls=_OneLineErrors,
    help="Parametric studies: sweeps, their heatmaps, the paper's figures 3 to 9.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
app.command("sweep")(sweep_command)
app.command("plot")(plot_command)
app.add_typer(study_app, name="study")
