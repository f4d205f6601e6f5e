"""``python -m quadbound.cli``: the ``quadbound`` command."""

from . import app

app()
