"""Every ``quadbound`` command: its help renders and reflows, bad input is one line, exit 2."""

from __future__ import annotations

import inspect

import pytest
import typer
from typer.main import get_command
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.cli.errors import friendly
from quadbound.cli.format import add, reflow
from quadbound.errors import ParameterError

runner = CliRunner()
WIDE = 120


def command_paths(group=None, prefix=()) -> list[tuple[str, ...]]:
    """Every leaf command of the click group, as its words after ``quadbound``."""
    group = get_command(app) if group is None else group
    paths = []
    for name, cmd in group.commands.items():
        if hasattr(cmd, "commands"):
            paths += command_paths(cmd, (*prefix, name))
        else:
            paths.append((*prefix, name))
    return paths


# a bad value for each command, refused before any long work ("DIR": a temporary folder,
# "FILE": a file in it)
BAD_INPUT = {
    ("simulate",): ["--r", "0"],
    ("gait",): ["--apex-height", "nan"],
    ("family",): ["--vary", "pitch_rate=1:-1"],
    ("size",): ["--motor", "496651"],
    ("design",): ["--r", "10:30"],
    ("mjcf",): ["--motor", "496651"],
    ("verify",): ["DIR", "--strides", "0"],
    ("urdf",): ["DIR"],  # no design.json there
    ("control",): ["--state-weights", "1,2"],
    ("sweep",): ["--vary", "nope=1:2:3", "--out", "DIR/s.zarr"],
    ("plot",): ["DIR/none.zarr"],
    ("explore",): ["--store", "DIR/none.zarr", "--no-show"],
    ("study", "list"): ["--bogus"],
    ("study", "findings"): ["--count", "2"],
    ("drives", "list"): ["--family", "nope"],
    ("drives", "fit"): ["--out", "FILE"],
    ("drives", "maps"): ["--hip-torque", "-1", "--hip-speed", "1", "--out", "DIR"],
    ("drives", "check-table4"): ["--bogus"],
    ("drives", "fig12"): ["--lengths", "a,b"],
    **{("study", f"fig{n}"): ["--workers", "1", "--scheduler", "tcp://h:1"] for n in range(3, 10)},
}
COMMANDS = command_paths()


def test_the_commands_are_all_here():
    assert set(COMMANDS) == set(BAD_INPUT)  # a new command needs its bad-input case here


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_help_renders(path):
    for columns in ("60", str(WIDE)):
        res = runner.invoke(app, [*path, "--help"], env={"COLUMNS": columns})
        assert res.exit_code == 0, res.output
        assert f"Usage: quadbound {' '.join(path)}" in res.stdout
        assert max(map(len, res.stdout.splitlines())) <= int(columns)


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_bad_input_is_one_error_line_and_exit_2(path, tmp_path):
    (tmp_path / "file").write_text("")
    places = {"DIR": str(tmp_path), "FILE": str(tmp_path / "file")}
    args = [a.replace("DIR", places["DIR"]) if a != "FILE" else places[a] for a in BAD_INPUT[path]]
    for bad in (args, ["--no-such-option"]):
        res = runner.invoke(app, [*path, *bad], env={"COLUMNS": str(WIDE)})
        assert res.exit_code == 2, res.output
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
        assert res.stdout == "" and "Traceback" not in res.output


def description(help_text: str) -> list[str]:
    """The help's prose: the lines between the usage line and the first panel."""
    lines = help_text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().startswith("Usage:"))
    end = next((i for i, line in enumerate(lines) if line.lstrip().startswith("╭")), len(lines))
    return [line.strip() for line in lines[start + 1 : end]]


def hard_wraps(help_text: str, width: int = WIDE) -> list[str]:
    """Prose lines broken before the terminal's edge: the next line's first word would fit."""
    prose = description(help_text)
    return [
        a
        for a, b in zip(prose, prose[1:], strict=False)
        if a and b and len(a) + 1 + len(b.split()[0]) <= width - 2
    ]


@pytest.mark.parametrize("path", COMMANDS, ids=" ".join)
def test_help_reflows(path):
    res = runner.invoke(app, [*path, "--help"], env={"COLUMNS": str(WIDE)})
    assert len([line for line in description(res.stdout) if line]) >= 1
    assert hard_wraps(res.stdout) == []


def test_a_hard_wrapped_docstring_is_caught_and_reflow_mends_it():
    def hello():
        """Say hello.

        A paragraph written over
        three short lines of source
        that the terminal should wrap.
        """

    def render(help_text: str) -> str:
        demo = typer.Typer(add_completion=False)
        demo.command("hello", help=help_text)(hello)
        demo.command("other")(lambda: None)
        res = runner.invoke(demo, ["hello", "--help"], env={"COLUMNS": str(WIDE)})
        return res.stdout.replace("Usage: root hello", "Usage: quadbound hello")

    wrapped = ["A paragraph written over", "three short lines of source"]
    assert hard_wraps(render(inspect.getdoc(hello))) == wrapped
    assert hard_wraps(render(reflow(hello.__doc__))) == []
    mounted = typer.Typer(add_completion=False)
    add(mounted, "hello", hello)
    add(mounted, "other", lambda: None)
    res = runner.invoke(mounted, ["hello", "--help"], env={"COLUMNS": str(WIDE)})
    assert "A paragraph written over three short lines of source that" in res.stdout


@pytest.mark.parametrize(
    ("exc", "code"),
    [(ParameterError("x = 1 is invalid"), 2), (FileNotFoundError("no such file"), 2),
     (RuntimeError("the solver failed"), 1), (OSError("disk full"), 1), (KeyboardInterrupt(), 130)],
)  # fmt: skip
def test_the_one_wrapper_maps_expected_failures_to_exit_codes(exc, code, capsys):
    def command():
        raise exc

    with pytest.raises(typer.Exit) as caught:
        friendly(command)()
    assert caught.value.exit_code == code
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


@pytest.mark.parametrize("exc", [KeyError("motor"), ValueError("shapes differ"), TypeError("x")])
def test_a_library_bug_is_not_bad_input(exc):
    def command():
        raise exc

    with pytest.raises(type(exc)):
        friendly(command)()


@pytest.mark.parametrize("command", ["size", "mjcf"])
def test_an_unknown_catalogue_id_is_bad_input(command, tmp_path):
    res = runner.invoke(app, [command, "--motor", "nope", "--gearhead", "203120"],
                        env={"COLUMNS": str(WIDE)})  # fmt: skip
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith("error: motor id 'nope' is not in the catalogue"), res.stderr
