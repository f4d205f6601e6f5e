"""A polish of the multipliers that fails where a test says: fixedpoint's monodromy_rows run
again without the polishing step at the chosen rows, which then hold what a failed step leaves
(the Jacobian at the row's own point, ``polished`` 0: _monodromy._polish's fallback)."""

import numpy as np

from quadbound.gait import fixedpoint as fpm

ROW_ARRAYS = slice(0, 3)  # par, apex, gtd: the inputs, then rtol, atol, tol, polish
OUTPUTS = slice(7, None)  # out, info, phases, nph, status, jac, polished


def fail_polish(monkeypatch, rows=slice(1, None, 2)) -> None:
    """Make the polish fail at ``rows`` (by default every other row) of each monodromy_rows
    call that fixedpoint makes."""
    real = fpm.monodromy_rows

    def monodromy_rows(*args):
        real(*args)
        inputs = [np.ascontiguousarray(a[rows]) for a in args[ROW_ARRAYS]]
        outputs = [np.ascontiguousarray(a[rows]) for a in args[OUTPUTS]]
        real(*inputs, *args[3:6], False, *outputs)
        for whole, part in zip(args[OUTPUTS], outputs, strict=True):
            whole[rows] = part

    monkeypatch.setattr(fpm, "monodromy_rows", monodromy_rows)
