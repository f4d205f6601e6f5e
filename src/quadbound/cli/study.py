"""``quadbound sweep``, ``quadbound plot``, ``quadbound study fig3 ... fig9`` and ``quadbound
study findings`` (the paper's findings and guidelines checked against the maps).

Exit codes: 0 done, 1 the run failed (one ``error: ...`` line), 2 bad input (one line, never a
traceback), 130 interrupted (the store keeps what was finished: run again to resume).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from ..errors import ParameterError
from ..study.evaluate import DEFAULT_EVALUATOR
from ..study.figures import FIGURES, StudyFigure
from ..study.grid import parse_assignment, parse_fixed, parse_grid
from ..study.parameters import PARAMETERS
from ..study.plot import COST_VARIABLES
from .format import add
from .format import console as format_console
from .options import LossOptions, grouped, option
from .robot import flag

EXECUTION = "Execution"


def _console() -> Console:
    """Made per call (the terminal width is read when printing); long lines are not broken."""
    return format_console(soft_wrap=True)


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
Workers = Annotated[
    int | None, option("local worker processes (default: all cores; 1: in this process)", EXECUTION)
]
SchedulerOption = Annotated[
    str | None,
    option("a Dask scheduler address, tcp://HOST:PORT (instead of --workers)", EXECUTION),
]
EvaluatorOption = Annotated[str, option("the point evaluator, module:function", EXECUTION)]
ChunkOption = Annotated[
    int | None, option("points per chunk (default: from the grid size and the workers)", EXECUTION)
]
ProgressOption = Annotated[
    bool | None,
    option("progress bar (default: on a terminal)", EXECUTION, "--progress/--no-progress"),
]


def _run(grid, fixed, out: Path, evaluator, workers, scheduler, chunk_size, progress):
    from quadbound.study._engine import run

    if out.suffix != ".zarr":
        raise ParameterError(f"--out = '{out}' is invalid: the store's name must end with .zarr")
    _check_execution(workers, scheduler)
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
    _print_outcome(outcome, out, time.perf_counter() - t0)
    return outcome.dataset


def _check_execution(workers, scheduler):
    if workers is not None and scheduler is not None:
        raise ParameterError("give either --workers or --scheduler, not both")


def _print_outcome(outcome, out, seconds: float, prefix: str = "", console=None) -> None:
    """One line: the points, those without a gait, what was computed, where it is stored."""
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
    where = f"; store: {out}" if out is not None else ""
    (console or _console()).print(
        f"{prefix}{st.points_total} points ({dims}), {failed} without a gait; {work}; "
        f"{seconds:.1f} s{where}"
    )


def sweep(
    *,
    vary: VaryOption,
    out: Annotated[Path, typer.Option("--out", help="the Zarr store, FILE.zarr (resumable)")],
    set_: SetOption = None,
    workers: Workers = None,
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


def plot(
    *,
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
    from quadbound.study._store import open_sweep
    from quadbound.study.plot import plot_study

    ds = _select(open_sweep(store), sel or [])
    fig = plot_study(ds, tuple(var) if var else COST_VARIABLES, x=x, y=y, stars=stars)
    folder = out if out is not None else store.parent
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{store.stem}.png"
    fig.savefig(path, dpi=110)
    _console().print(f"wrote {path}")


def list_figures():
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
    def command(
        *,
        out: Annotated[Path, typer.Option("--out", help="folder for the store and the PNG")] = Path(
            "out/study"
        ),
        count: Annotated[
            int | None, typer.Option(help="points along each axis (default: the definition's)")
        ] = None,
        workers: Workers = None,
        scheduler: SchedulerOption = None,
        evaluator: EvaluatorOption = DEFAULT_EVALUATOR,
        chunk_size: ChunkOption = None,
        progress: ProgressOption = None,
    ):
        from quadbound.study.findings import figure_store, run_figure

        _check_execution(workers, scheduler)
        suffix = "" if count is None else f"-{count}"
        t0 = time.perf_counter()
        options = dict(workers=workers, scheduler=scheduler, chunk_size=chunk_size)
        outcome = run_figure(fig, count, out, evaluator=evaluator, progress=progress, **options)
        _print_outcome(outcome, figure_store(fig, count, out), time.perf_counter() - t0)
        ds = outcome.dataset
        path = out / f"{fig.name}{suffix}.png"
        fig.plot(ds).savefig(path, dpi=110)
        _console().print(f"wrote {path}")

    command.__doc__ = (
        f"{fig.title}: sweep {', '.join(a.spec for a in (fig.lines, fig.y, fig.x) if a)} "
        f"with {', '.join(f'{k}={v:g}' for k, v in fig.fixed.items())}; store and PNG in --out."
    )
    return command


VERDICT_STYLES = {
    "agree": "green",
    "partly": "yellow",
    "disagree": "bold red",
    "inconclusive": "dim",
}


@grouped(defaults=dict.fromkeys(LossOptions.names()), loss=LossOptions)
def findings(
    *,
    count: Annotated[
        int,
        typer.Option(
            help="points along each axis of every figure (a pitch-rate axis gets 0 added when "
            "the count misses it). Measured on 2 shared cores: 21: 16 s, 41: 21 s; 8-11 s when "
            "the stores hold the sweeps; the first run on a machine also compiles the model: "
            "21: 2.8 min, 41: 4.3 min"
        ),
    ] = 21,
    set_: SetOption = None,
    loss: LossOptions,
    workers: Workers = None,
    out: Annotated[
        Path, typer.Option("--out", help="folder for the sweeps' stores (shared with figN)")
    ] = Path("out/study"),
    json_: Annotated[
        bool, typer.Option("--json", help="print the results as JSON (nothing else on stdout)")
    ] = False,
    plots: Annotated[
        bool, typer.Option("--plots/--no-plots", help="also draw the figures' PNGs in --out")
    ] = False,
    evaluator: EvaluatorOption = DEFAULT_EVALUATOR,
    progress: ProgressOption = None,
):
    """Check the paper's Findings 1-6 and Guidelines 1-3 (section 7) against the model's maps.

    Sweeps Figs. 3-9 at --count points per axis (resumable stores in --out, the same as
    'quadbound study figN --count N'), then prints, for each claim, what the maps show and the
    verdict: agree, partly, disagree or inconclusive. The model is the judge, not the text.

    The verdicts depend on the values each figure holds fixed (see 'quadbound study list'):
    --set NAME=VALUE (NAME: r, p, j, apex_height, froude, pitch_rate) and the loss options
    hold that value fixed instead, in every figure that does not vary it (a figure that varies
    it keeps its axis); the report states the values every sweep held.
    """
    import json

    from quadbound.study.findings import LOSSES, SHAPE_AND_TARGET, branch_note, check_findings

    fixed = parse_fixed(set_ or [])
    for name in fixed:
        if name in LOSSES:
            raise ParameterError(f"--set {name}: give the losses as {flag(name)} VALUE")
        if name not in SHAPE_AND_TARGET:
            raise ParameterError(f"--set {name}: not a value the findings' figures hold fixed")
    fixed.update(loss.values())
    notes = []
    if isinstance(count, int) and count < 3:
        raise ParameterError(f"--count = {count} is invalid: it must be >= 3")
    # with --json stdout carries the JSON only: the sweeps' lines go to stderr
    console = Console(stderr=True, soft_wrap=True) if json_ else _console()

    def on_sweep(fig, store, outcome, seconds):
        if plots:
            fig.plot(outcome.dataset).savefig(store.with_suffix(".png"), dpi=110)
        _print_outcome(outcome, store, seconds, prefix=f"{fig.name}: ", console=console)
        note = branch_note(fig, outcome.dataset)
        if note:
            notes.append(note)

    results = check_findings(
        count, workers, out, evaluator=evaluator, progress=progress, fixed=fixed, on_sweep=on_sweep
    )
    for note in notes:
        console.print(f"note: {note}")
    if json_:
        typer.echo(json.dumps([r.to_dict() for r in results], indent=1))
        return
    _print_findings(results, count, fixed)


def _fixed_lines(results, overrides) -> list[str]:
    """One line per figure: the values its sweep held fixed, those set by the options marked."""
    from quadbound.study.maprows import _sym

    seen = {}
    for r in results:
        seen.update(r.fixed)
    lines = []
    for name in sorted(seen, key=lambda f: int(f.removeprefix("fig"))):
        values = ", ".join(
            f"{_sym(k)} {v:g}{' (set)' if k in overrides else ''}" for k, v in seen[name].items()
        )
        lines.append(f"  {name}: {values}")
    return lines


def _print_findings(results, count, overrides=None) -> None:
    from rich import box
    from rich.table import Table

    console = _console()
    if not console.is_terminal:
        console = Console(soft_wrap=False, width=200)
    table = Table(
        title=f"the paper's findings against the model's maps ({count} x {count})",
        box=box.SIMPLE_HEAD,
        show_lines=True,
        expand=False,
    )
    table.add_column("finding", no_wrap=True)
    table.add_column("the paper claims", ratio=2)
    table.add_column("the model shows", ratio=4)
    table.add_column("verdict", no_wrap=True)
    table.add_column("the text's reasons, checked", ratio=3)
    for r in results:
        figs = ", ".join(str(n) for n in r.figures)
        table.add_row(
            f"{r.key}\n(Fig. {figs})",
            r.claim,
            r.model_shows,
            f"[{VERDICT_STYLES[r.verdict]}]{r.verdict}[/]",
            r.supporting or "-",
        )
    overrides = overrides or {}
    given = ", ".join(f"{k} = {v:g}" for k, v in overrides.items())
    console.print(
        "held fixed (each figure's own values" + (f"; set here: {given}" if given else "") + "):"
    )
    for line in _fixed_lines(results, overrides):
        console.print(line)
    console.print(table)
    tally = ", ".join(
        f"{sum(r.verdict == v for r in results)} {v}"
        for v in VERDICT_STYLES
        if any(r.verdict == v for r in results)
    )
    console.print(f"{len(results)} claims: {tally}")


def study_group() -> typer.Typer:
    """``quadbound study``: list, fig3 ... fig9, findings."""
    group = typer.Typer(
        help="The paper's parametric studies (section 7): sweep and draw figures 3 to 9.",
        no_args_is_help=True,
        add_completion=False,
    )
    add(group, "list", list_figures)
    for fig in FIGURES.values():
        add(group, fig.name, _figure_command(fig))
    add(group, "findings", findings)
    return group
