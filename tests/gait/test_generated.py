"""The generated DOP853 files are up to date with their generator and with scipy's tableau."""

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as dop

from quadbound.gait import _dop853_tableau, _generate_dop853


def test_generated_files_are_up_to_date():
    assert _generate_dop853.TARGET.read_text() == _generate_dop853.source()
    assert _generate_dop853.TABLEAU.read_text() == _generate_dop853.tableau_source()


def test_tableau_literals_equal_scipys_arrays_exactly():
    for name in _generate_dop853.TABLEAU_NAMES:
        np.testing.assert_array_equal(np.array(getattr(_dop853_tableau, name)), getattr(dop, name))
