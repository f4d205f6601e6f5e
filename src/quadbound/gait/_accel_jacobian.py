"""The Jacobian of the passive template's accelerations (dynamics.passive_accel) over the body
positions and the toes: the variational equations' Df in stance (gait/_sensitivity.py)."""

import math

from numba import njit

from ..model.layout import P_J, P_P, P_R
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF

_NO_LEG = (0.0,) * 12


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _leg_jacobian(x, y, c, sn, sp, r, toe):
    """Derivatives of one leg's terms (f dx, f dy, f M) of the passive accelerations
    (dynamics.passive_accel: f = r (1 - l) / l, M = cos(th) y - sin(th) (x - toe)) over
    (x, y, theta, toe), as a flat tuple of 3 rows of 4; ``sp``: the hip's offset s_i p."""
    ex = x - toe
    dx = ex + sp * c
    dy = y + sp * sn
    q = dx * dx + dy * dy
    l = math.sqrt(q)
    f = r / l - r
    fl = -r / (l * q)  # df/d(dx) = fl dx, df/d(dy) = fl dy
    f_x = fl * dx
    f_y = fl * dy
    f_th = fl * sp * (dy * c - dx * sn)
    m = c * y - sn * ex
    return (
        f_x * dx + f,
        f_y * dx,
        f_th * dx - f * sp * sn,
        -f_x * dx - f,
        f_x * dy,
        f_y * dy + f,
        f_th * dy + f * sp * c,
        -f_x * dy,
        f_x * m - f * sn,
        f_y * m + f * c,
        f_th * m - f * (sn * y + c * ex),
        -f_x * m + f * sn,
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def accel_jacobian(x, y, c, sn, par, cb, cf, tb, tf):
    """The 3 x 5 Jacobian of passive_accel's (xdd, ydd, thetadd) over (x, y, theta, toe_b,
    toe_f), row-major in a flat tuple."""
    p = par[P_P]
    r = par[P_R]
    w = 1.0 / (par[P_J] * p)
    b = _leg_jacobian(x, y, c, sn, -p, r, tb) if cb else _NO_LEG
    f = _leg_jacobian(x, y, c, sn, p, r, tf) if cf else _NO_LEG
    return (
        b[0] + f[0],
        b[1] + f[1],
        b[2] + f[2],
        b[3],
        f[3],
        b[4] + f[4],
        b[5] + f[5],
        b[6] + f[6],
        b[7],
        f[7],
        w * (f[8] - b[8]),
        w * (f[9] - b[9]),
        w * (f[10] - b[10]),
        -w * b[11],
        w * f[11],
    )
