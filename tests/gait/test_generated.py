"""The generated DOP853 files are up to date with their generator and with scipy's tableau."""

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as dop

from quadbound.gait import _dop853_tableau, _generate_dop853


def test_generated_files_are_up_to_date():
    assert _generate_dop853.TABLEAU.read_text() == _generate_dop853.tableau_source()


def test_tableau_literals_equal_scipys_arrays_exactly():
    for name in _generate_dop853.TABLEAU_NAMES:
        np.testing.assert_array_equal(np.array(getattr(_dop853_tableau, name)), getattr(dop, name))


def test_the_passive_steps_error_terms_are_the_tableaus_nonzero_weights():
    """gait/_dop853_passive.py sums the error estimate over E5's and BHH's nonzero weights
    only, named by index: they must be all of them."""
    from quadbound.gait import _dop853_passive

    assert np.flatnonzero(_dop853_passive._BHH).tolist() == [0, 8, 11]
    assert np.flatnonzero(_dop853_passive._E5[:12]).tolist() == [0, 5, 6, 7, 8, 9, 10, 11]
    assert _dop853_passive._E5[12] == 0.0
