"""The quadbound command line run in-process, its JSON read."""

import json

from typer.testing import CliRunner

from quadbound.cli import app


def cli_json(args):
    """What ``quadbound *args`` prints as JSON (the command must exit 0)."""
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return json.loads(result.output)
