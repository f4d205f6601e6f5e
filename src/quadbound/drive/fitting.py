"""Least-squares fits in log space, each returning a frozen :class:`FitResult`.

* :func:`fit_factor` -- one-factor law ``y = C f(x)`` with ``f`` known: least squares on
  ``ln y = ln C + ln f``, so ``C`` is the geometric mean of ``y / f``.
* :func:`fit_rate` -- exponential law ``y = exp(a N)``: least squares on ``ln y = a N`` through
  the origin (Table 3's ``exp(C1 N)`` and ``100 exp(-C2 N)``).
* :func:`fit_power_law` -- two-parameter law ``y = (x / x_ref)^b``: least squares on
  ``ln y = b ln x - b ln x_ref`` (eq. 54).

Quality is reported in log space: ``r2_log = 1 - SS_res / SS_tot`` of ``ln y`` (0 for a law
with no dependence on x, e.g. a constant density; it can be negative for a through-origin fit),
``scatter = exp(std of the log residuals)`` (the typical multiplicative error, "x/÷"), the number
of points, the standard error (delta method) and a 95 % confidence interval from Student's t.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from quadbound.errors import ParameterError


@dataclass(frozen=True)
class FitResult:
    """One fitted factor beside the paper's value."""

    name: str  # key, e.g. "tau_stall"
    symbol: str  # as in the paper, e.g. "tau_stall*"
    law: str  # e.g. "tau_stall = C m_m g s_m"
    factor: float
    std_error: float  # standard error of the factor
    ci95_low: float
    ci95_high: float
    r2_log: float
    n: int
    scatter: float  # geometric scatter exp(s) of the log residuals
    paper: float  # the paper's value (nan if it gives none)
    unit: str
    method: str
    data: str  # which data were fitted

    @property
    def ratio_to_paper(self) -> float:
        return self.factor / self.paper if self.paper else math.nan

    def to_dict(self) -> dict:
        return dict(asdict(self), ratio_to_paper=self.ratio_to_paper)


def _clean(*arrays) -> list[np.ndarray]:
    a = [np.asarray(x, dtype=float).ravel() for x in arrays]
    ok = np.ones(a[0].shape, dtype=bool)
    for x in a:
        ok &= np.isfinite(x) & (x > 0)
    return [x[ok] for x in a]


def _quality(logy: np.ndarray, resid: np.ndarray, n_params: int) -> tuple[float, float, float]:
    dof = max(len(logy) - n_params, 1)
    s = math.sqrt(float(np.sum(resid**2)) / dof)
    ss_tot = float(np.sum((logy - logy.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / ss_tot if ss_tot > 0 else 0.0
    from scipy import stats  # imported here: scipy.stats is slow to import

    return s, r2, float(stats.t.ppf(0.975, dof))


def _need(n: int, minimum: int, what: str) -> None:
    if n < minimum:
        raise ParameterError(f"{what}: {n} usable data points, at least {minimum} are needed")


def fit_factor(y, f, **meta) -> FitResult:
    """Fit ``y = C f`` in log space (``f`` is the law evaluated at each point)."""
    y, f = _clean(y, f)
    _need(len(y), 2, meta.get("name", "fit"))
    logy = np.log(y)
    d = logy - np.log(f)
    lnc = float(d.mean())
    s, r2, t = _quality(logy, d - lnc, 1)
    se = s / math.sqrt(len(y))
    c = math.exp(lnc)
    return FitResult(
        factor=c,
        std_error=c * se,
        ci95_low=math.exp(lnc - t * se),
        ci95_high=math.exp(lnc + t * se),
        r2_log=r2,
        n=len(y),
        scatter=math.exp(s),
        method="least squares on ln y (geometric mean of y / f)",
        **meta,
    )


def fit_rate(n_stages, y, *, sign: float = 1.0, **meta) -> FitResult:
    """Fit ``y = exp(sign * a * N)`` by least squares on ``ln y = sign * a * N`` (through 0)."""
    n_stages, y = _clean(n_stages, y)
    _need(len(y), 2, meta.get("name", "fit"))
    logy = np.log(y)
    a = sign * float(np.sum(n_stages * logy) / np.sum(n_stages**2))
    resid = logy - sign * a * n_stages
    s, r2, t = _quality(logy, resid, 1)
    se = s / math.sqrt(float(np.sum(n_stages**2)))
    return FitResult(
        factor=a,
        std_error=se,
        ci95_low=a - t * se,
        ci95_high=a + t * se,
        r2_log=r2,
        n=len(y),
        scatter=math.exp(s),
        method="least squares on ln y = ±C N through the origin",
        **meta,
    )


def fit_power_law(x, y, *, names, symbols, papers, law: str, data: str):
    """Fit ``y = (x / x_ref)^b``; return ``(x_ref, b)`` as two FitResults sharing r2/n/scatter."""
    x, y = _clean(x, y)
    _need(len(y), 3, names[0])
    lx, ly = np.log(x), np.log(y)
    design = np.column_stack([lx, np.ones_like(lx)])
    (b, c), *_ = np.linalg.lstsq(design, ly, rcond=None)
    resid = ly - design @ np.array([b, c])
    s, r2, t = _quality(ly, resid, 2)
    cov = s**2 * np.linalg.inv(design.T @ design)
    se_b = math.sqrt(cov[0, 0])
    ln_ref = -c / b
    # delta method for ln x_ref = -c / b
    grad = np.array([c / b**2, -1.0 / b])
    se_ln_ref = math.sqrt(float(grad @ cov @ grad))
    ref = math.exp(ln_ref)
    common: dict[str, Any] = dict(
        r2_log=r2,
        n=len(y),
        scatter=math.exp(s),
        law=law,
        data=data,
        method="least squares on ln y = b ln x + c; x_ref = exp(-c / b)",
    )
    ref_fit = FitResult(
        name=names[0],
        symbol=symbols[0],
        factor=ref,
        std_error=ref * se_ln_ref,
        ci95_low=math.exp(ln_ref - t * se_ln_ref),
        ci95_high=math.exp(ln_ref + t * se_ln_ref),
        paper=papers[0],
        unit="-",
        **common,
    )
    exp_fit = FitResult(
        name=names[1],
        symbol=symbols[1],
        factor=float(b),
        std_error=se_b,
        ci95_low=float(b - t * se_b),
        ci95_high=float(b + t * se_b),
        paper=papers[1],
        unit="-",
        **common,
    )
    return ref_fit, exp_fit
