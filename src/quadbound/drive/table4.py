"""Check the paper's Table 4 against the sizing equations (docs/errata.md, E9-E12).

The example is re-sized from the paper's own inputs (m = 10 kg, s_m = 34.08 mm, g_p = 43,
r = 25, p = 0.7431, j = 1, Table 3 factors, rho = 224.2 kg/m^3, g = 9.81) with the motor mass
0.190 kg that the table's other entries imply. The check uses the *unconstrained* ratios
(M from eq. 48, L from eq. 50), which is what Table 4 shows; the sizing is run with a small
hip demand (tau* = 0.01, omega* = 1: L_min = 0.33 and M_max ~ 2000, far from L = 10.74 and
M = 52.6) so that the limits do not bind, and the result says whether they did.

Each entry is compared within ``rtol`` (default 1e-3, one unit in the 4th significant digit the
table prints) and reported consistent / inconsistent with the reason.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

from .. import defaults
from ..defaults import GRAVITY, TABLE4_MOTOR_MASS
from .factors import ScalingFactors
from .scaling import PAPER_BODY_DENSITY, get_factors
from .sizing import Sizing, size

if TYPE_CHECKING:
    import xarray

TABLE4_PRINTED = dict(
    motor_mass=19.00e-3,
    motor_size=34.08e-3,
    reduction=43.00,
    robot_mass=10.00,
    payload=8.625,
    r=25.00,
    p=0.7431,
    leg_length=0.3661,
    leg_stiffness=3.349e3,
    body_length=540.0e-3,
    inertia=2.917,
)
CHECK_DEMAND = dict(hip_torque=0.01, hip_speed=1.0)


@dataclass(frozen=True)
class Table4Entry:
    parameter: str
    symbol: str
    unit: str
    printed: float
    computed: float
    consistent: bool
    reason: str


@dataclass(frozen=True)
class Table4Check:
    """Per-entry verdicts plus the sizing they were computed from."""

    entries: tuple[Table4Entry, ...]
    sizing: Sizing
    binding_limit: str

    @property
    def consistent(self) -> dict[str, bool]:
        return {e.parameter: e.consistent for e in self.entries}

    @property
    def inconsistent(self) -> tuple[Table4Entry, ...]:
        return tuple(e for e in self.entries if not e.consistent)

    def __getitem__(self, parameter: str) -> Table4Entry:
        return next(e for e in self.entries if e.parameter == parameter)

    def to_dict(self) -> dict:
        return dict(entries=[asdict(e) for e in self.entries], binding_limit=self.binding_limit)

    def to_xarray(self) -> xarray.Dataset:
        import xarray as xr

        keys = ("symbol", "unit", "printed", "computed", "consistent", "reason")
        cols = {k: ("entry", [getattr(e, k) for e in self.entries]) for k in keys}
        return xr.Dataset(
            cols,
            coords={"entry": [e.parameter for e in self.entries]},
            attrs={"binding_limit": self.binding_limit},
        )

    def __str__(self) -> str:
        lines = [f"{'entry':15s} {'printed':>10s} {'computed':>10s}  verdict"]
        for e in self.entries:
            verdict = "consistent" if e.consistent else "INCONSISTENT"
            lines.append(
                f"{e.parameter:15s} {e.printed:10.4g} {e.computed:10.4g}  {verdict}: {e.reason}"
            )
        return "\n".join(lines)


def _close(a: float, b: float, rtol: float) -> bool:
    return math.isclose(a, b, rel_tol=rtol)


def check_table4(
    *,
    rtol: float = 1e-3,
    factors: ScalingFactors | str = defaults.FACTORS,
    rho: float = PAPER_BODY_DENSITY,
    g: float = GRAVITY,
    hip_torque: float = CHECK_DEMAND["hip_torque"],
    hip_speed: float = CHECK_DEMAND["hip_speed"],
) -> Table4Check:
    """Re-derive Table 4 and report each entry as consistent or not, with the reason."""
    f = get_factors(factors)
    t = TABLE4_PRINTED
    m, s_m, g_p = t["robot_mass"], t["motor_size"], t["reduction"]
    res = size(
        m,
        TABLE4_MOTOR_MASS,
        s_m,
        g_p,
        hip_torque=hip_torque,
        hip_speed=hip_speed,
        r=t["r"],
        p=t["p"],
        j=1.0,
        factors=f,
        rho=rho,
        g=g,
    )
    mass_ratio = float(res.mass_ratio_target)  # unconstrained (48)
    length_ratio = float(res.length_ratio_density)  # unconstrained (50)
    unit = 1.0 + float(f.gear_mass_increase(g_p))
    l0 = length_ratio * s_m
    payload = TABLE4_MOTOR_MASS * (mass_ratio - 4 * unit)
    k_leg = t["r"] * m * g / (2 * l0)
    half = t["p"] * l0
    inertia_j1 = m * half**2
    mm_from_payload = (m - t["payload"]) / (4 * unit)  # (55) solved for m_m
    length_printed = t["leg_length"] / s_m
    mm_from_length = m / (rho * length_printed**3 / f.rho_m)  # (49)-(50) solved for m_m

    def entry(name, symbol, unit_, computed, ok, reason):
        return Table4Entry(name, symbol, unit_, t.get(name, math.nan), computed, ok, reason)

    entries = [
        entry(
            "motor_mass",
            "m_m",
            "kg",
            mm_from_payload,
            _close(t["motor_mass"], mm_from_payload, rtol),
            f"printed 19.00e-3 kg is 10x too small: eq. (55) with m_p = 8.625 kg needs "
            f"m_m = {mm_from_payload:.4f} kg and eq. (50) with L = l0/s_m = "
            f"{length_printed:.3f} needs {mm_from_length:.4f} kg (docs/errata.md#E9)",
        ),
        entry(
            "motor_size",
            "s_m",
            "m",
            t["leg_length"] / length_ratio,
            _close(length_printed, length_ratio, rtol),
            f"input; l0/s_m = {length_printed:.4f} matches eq. (50) L = {length_ratio:.4f} "
            f"(with m_m = {TABLE4_MOTOR_MASS} kg)",
        ),
        entry(
            "reduction",
            "g_p",
            "-",
            g_p,
            True,
            "input; with m_m = 0.190 kg it reproduces m_p through eqs. (54)-(55)",
        ),
        entry(
            "robot_mass",
            "m",
            "kg",
            float(res.robot_mass),
            _close(m, float(res.robot_mass), rtol),
            f"target mass; limits binding: {res.binding_limit.item()}",
        ),
        entry(
            "payload",
            "m_p",
            "kg",
            payload,
            _close(t["payload"], payload, rtol),
            f"eq. (55): m_m (M - 4 (1 + (43/124.6)^(1/5))) with M = {mass_ratio:.3f}",
        ),
        entry("r", "r", "-", t["r"], True, "input (eq. 33 range 10-30)"),
        entry("p", "p", "-", t["p"], True, "input (eq. 33 range 0.25-1)"),
        entry(
            "leg_length",
            "l0",
            "m",
            l0,
            _close(t["leg_length"], l0, rtol),
            f"l0 = L s_m with L = cbrt(rho_m/rho M) = {length_ratio:.4f}",
        ),
        entry(
            "leg_stiffness",
            "k",
            "N/m",
            k_leg,
            _close(t["leg_stiffness"], k_leg, rtol),
            f"per physical leg r m g/(2 l0) with g = {g}; the virtual leg has {2 * k_leg:.0f} N/m",
        ),
        entry(
            "body_length",
            "d",
            "m",
            2 * half,
            _close(t["body_length"], 2 * half, rtol),
            f"labelled d, but eq. (16) d = p l0 = {half * 1e3:.1f} mm; the hip-to-hip length "
            f"2 p l0 = {2e3 * half:.1f} mm is {abs(2 * half / t['body_length'] - 1):.1%} "
            f"from the printed 540.0 mm",
        ),
        entry(
            "inertia",
            "j",
            "kg m^2",
            inertia_j1,
            _close(t["inertia"], inertia_j1, rtol),
            f"labelled j (dimensionless, unit j adopted in the text) but in kg m^2; "
            f"J = j m d^2 (d = p l0) = {inertia_j1:.3f} kg m^2 for j = 1; the printed 2.917 is "
            f"m (0.540 m)^2 = {m * 0.540**2:.3f}, i.e. j = 1 on the full body length "
            f"(docs/errata.md#E12)",
        ),
    ]
    return Table4Check(tuple(entries), res, str(res.binding_limit.item()))
