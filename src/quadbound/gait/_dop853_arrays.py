"""The DOP853 tableau (_dop853_tableau.py, generated) as numpy arrays: the compiled kernels'
globals (numba freezes a global array into the code that reads it)."""

import numpy as np

from . import _dop853_tableau as _dop

A = np.array(_dop.A)
B = np.array(_dop.B)
C = np.array(_dop.C)
D = np.array(_dop.D)
E3 = np.array(_dop.E3)
E5 = np.array(_dop.E5)
N_STAGES = 12  # DOP853's stages per step (the 13th is the next step's first)
