"""Scaling-law fits: synthetic data with a known law, and the shipped catalogue."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from quadbound.drive import (
    PAPER_FACTORS,
    BodyCatalogue,
    GearheadCatalogue,
    MotorCatalogue,
    combine,
    fit_body_density,
    fit_efficiency_stages,
    fit_factor,
    fit_gear_mass,
    fit_gearhead_speed,
    fit_max_cont_torque,
    fit_motor_density,
    fit_no_load_speed,
    fit_power_law,
    fit_rate,
    fit_reduction_stages,
    fit_report,
    fit_stall_torque,
    get_factors,
    load_gearheads,
    load_motors,
    refit_factors,
    shipped_fit_report,
)
from quadbound.errors import ParameterError

G = 9.81
RAW = Path(__file__).resolve().parents[3] / "shared" / "data"


def noise(rng, n, sigma):
    return np.exp(rng.normal(0.0, sigma, n))


def synthetic_motors(rng, n=200, sigma=0.1, rho=5300.0, c_speed=80.0, c_stall=12.0, c_cont=0.9):
    d = rng.uniform(0.006, 0.09, n)
    length = d * rng.uniform(0.5, 3.0, n)
    size = np.cbrt(math.pi * (d / 2) ** 2 * length)
    mass = rho * size**3 * noise(rng, n, sigma)
    cols = dict(
        id=[f"m{i}" for i in range(n)],
        manufacturer=["synthetic"] * n,
        series=[""] * n,
        mass_kg=mass,
        diameter_m=d,
        length_m=length,
        size_m=size,
        size_source=["volume"] * n,
        size_density_kg_m3=np.full(n, np.nan),
        no_load_speed_rad_s=c_speed * np.sqrt(G / size) * noise(rng, n, sigma),
        stall_torque_Nm=c_stall * mass * G * size * noise(rng, n, sigma),
        max_cont_torque_Nm=c_cont * mass * G * size * noise(rng, n, sigma),
        max_speed_rad_s=np.full(n, np.nan),
        nominal_voltage_V=np.full(n, 24.0),
        torque_constant_Nm_per_A=np.full(n, np.nan),
        terminal_resistance_ohm=np.full(n, np.nan),
        source=[""] * n,
    )
    return MotorCatalogue(**cols)


def synthetic_gearheads(rng, n=300, sigma=0.1, c_speed=50.0, c1=1.5, c2=0.12):
    stages = rng.integers(1, 6, n)
    d = rng.uniform(0.01, 0.08, n)
    length = d * rng.uniform(0.8, 2.5, n)
    size = np.cbrt(math.pi * (d / 2) ** 2 * length)
    cols = dict(
        id=[f"g{i}" for i in range(n)],
        manufacturer=["synthetic"] * n,
        series=[""] * n,
        gear_type=["GP"] * n,
        version=[""] * n,
        diameter_m=d,
        length_m=length,
        size_m=size,
        mass_kg=np.full(n, 0.1),
        reduction=np.exp(c1 * stages) * noise(rng, n, sigma),
        reduction_nominal=np.full(n, np.nan),
        stages=stages,
        efficiency=np.exp(-c2 * stages) * noise(rng, n, sigma * 0.1),
        max_cont_torque_Nm=np.full(n, 1.0),
        max_int_torque_Nm=np.full(n, np.nan),
        max_input_speed_rad_s=c_speed * np.sqrt(G / size) * noise(rng, n, sigma),
        max_int_input_speed_rad_s=np.full(n, np.nan),
        source=[""] * n,
    )
    return GearheadCatalogue(**cols)


# ---- generic fits -------------------------------------------------------------------------------
def test_fit_factor_exact_and_noisy():
    x = np.geomspace(1e-3, 1, 30)
    exact = fit_factor(3.3 * x**2, x**2, name="t", symbol="t", law="", paper=3.0, unit="-", data="")
    assert exact.factor == pytest.approx(3.3, rel=1e-12)
    assert exact.r2_log == pytest.approx(1.0) and exact.scatter == pytest.approx(1.0)
    assert exact.ratio_to_paper == pytest.approx(1.1)
    rng = np.random.default_rng(1)
    y = 3.3 * x**2 * noise(rng, 30, 0.2)
    fit = fit_factor(y, x**2, name="t", symbol="t", law="", paper=3.0, unit="-", data="")
    assert fit.ci95_low < 3.3 < fit.ci95_high
    # the log-space estimate is the geometric mean of y / f
    assert fit.factor == pytest.approx(np.exp(np.mean(np.log(y / x**2))))
    assert fit.scatter == pytest.approx(math.exp(np.std(np.log(y / x**2), ddof=1)), rel=1e-9)
    assert fit.n == 30


def test_fit_factor_ignores_missing_and_needs_two_points():
    fit = fit_factor([1.0, 2.0, np.nan, -1.0], [1.0, 1.0, 1.0, 1.0], name="t", symbol="t",
                     law="", paper=1.0, unit="-", data="")  # fmt: skip
    assert fit.n == 2
    with pytest.raises(ParameterError, match="usable data points"):
        fit_factor([1.0], [1.0], name="t", symbol="t", law="", paper=1.0, unit="-", data="")


def test_fit_rate_and_power_law_recover_known_laws():
    n = np.repeat(np.arange(1, 6), 10)
    fit = fit_rate(n, np.exp(1.4 * n), name="c1", symbol="C1", law="", paper=1.4, unit="-",
                   data="")  # fmt: skip
    assert fit.factor == pytest.approx(1.4, rel=1e-12)
    fit = fit_rate(n, np.exp(-0.1 * n), sign=-1.0, name="c2", symbol="C2", law="", paper=0.1,
                   unit="-", data="")  # fmt: skip
    assert fit.factor == pytest.approx(0.1, rel=1e-12)
    rng = np.random.default_rng(2)
    g = np.geomspace(3, 3000, 400)
    ref, exp = fit_power_law(g, (g / 124.6) ** 0.2 * noise(rng, 400, 0.05),
                             names=("r", "e"), symbols=("r", "e"), papers=(124.6, 0.2), law="",
                             data="")  # fmt: skip
    assert ref.ci95_low < 124.6 < ref.ci95_high
    assert exp.ci95_low < 0.2 < exp.ci95_high
    assert ref.factor == pytest.approx(124.6, rel=0.15)


# ---- each Table-3 law on a synthetic catalogue ---------------------------------------------------
def test_motor_laws_recovered_from_synthetic_catalogue():
    motors = synthetic_motors(np.random.default_rng(3))
    cases = [(fit_no_load_speed(motors), 80.0), (fit_stall_torque(motors), 12.0),
             (fit_max_cont_torque(motors), 0.9), (fit_motor_density(motors), 5300.0)]  # fmt: skip
    for fit, truth in cases:
        assert fit.ci95_low < truth < fit.ci95_high, fit.name
        assert fit.factor == pytest.approx(truth, rel=0.05), fit.name
        assert fit.n == 200


def test_gearhead_laws_recovered_from_synthetic_catalogue():
    gears = synthetic_gearheads(np.random.default_rng(4))
    for fit, truth in ((fit_gearhead_speed(gears), 50.0), (fit_reduction_stages(gears), 1.5),
                       (fit_efficiency_stages(gears), 0.12)):  # fmt: skip
        assert fit.factor == pytest.approx(truth, rel=0.03), fit.name
        assert fit.ci95_low < truth < fit.ci95_high, fit.name


def test_density_fit_uses_only_rows_of_known_volume():
    motors = load_motors()
    fit = fit_motor_density(motors)
    assert fit.n == 76  # the Faulhaber motors; maxon sizes came from this very density
    assert fit.factor == pytest.approx(load_motors().size_density_kg_m3[0], rel=1e-12)


def test_body_density_synthetic_and_shipped():
    rng = np.random.default_rng(5)
    leg = np.geomspace(0.05, 1.5, 20)
    bodies = BodyCatalogue(id=[f"b{i}" for i in range(20)], group=["animal"] * 20,
                           mass_kg=224.2 * leg**3 * noise(rng, 20, 0.1), leg_length_m=leg,
                           leg_length_definition=[""] * 20, confidence=[""] * 20,
                           source=[""] * 20)  # fmt: skip
    fit = fit_body_density(bodies)
    assert fit.ci95_low < 224.2 < fit.ci95_high
    report = shipped_fit_report()
    # SOURCES / checks file: Herr et al. animals give m / l^3 with geometric mean 346
    assert report["rho_animals"].factor == pytest.approx(346.4, abs=0.5)
    assert report["rho_animals"].n == 6 and report["rho_robots"].n == 6
    assert report["rho_all"].paper == 224.2


# ---- the shipped catalogue: reported values and the independent checks ---------------------------
SHIPPED = dict(omega_o=156.21, tau_stall=10.191, tau_max=0.83033, rho_m=5114.9, omega_g=52.932,
               c1=1.5644, c2=0.12388, gear_mass_ref=1267.3, gear_mass_exp=0.17259,
               rho_animals=346.41, rho_robots=212.07, rho_all=271.04)  # fmt: skip


def test_shipped_fit_report_values():
    report = shipped_fit_report()
    for name, value in SHIPPED.items():
        assert report[name].factor == pytest.approx(value, rel=2e-4), name
    assert report["omega_g"].n == 2012  # GP/GPX planetary heads only
    assert report["tau_stall"].n == 414  # maxon + Faulhaber, T-motor not fitted
    for name in ("omega_o", "omega_g", "tau_stall", "tau_max", "rho_m", "c1", "c2"):
        assert report[name].paper == getattr(PAPER_FACTORS, name)


def test_shipped_fits_agree_with_the_checks_in_the_data_folder():
    """chatzakos2009_reported_values_and_checks.csv quotes independent fits of the same data."""
    report = shipped_fit_report()
    assert report["omega_g"].factor == pytest.approx(52.9, abs=0.05)
    assert report["c1"].factor == pytest.approx(1.56, abs=0.005)
    assert report["c2"].factor == pytest.approx(0.124, abs=0.0005)
    motors = load_motors()
    faul = motors.where(manufacturer="faulhaber")
    assert fit_stall_torque(faul).factor == pytest.approx(5.4, abs=0.05)
    assert fit_max_cont_torque(faul).factor == pytest.approx(0.99, abs=0.005)
    assert np.median(faul.mass_kg / faul.size_m**3) == pytest.approx(5299, abs=1)
    # maxon EC stall torque with s_m from mass / 5282 (the check's convention): 11.9
    maxon = motors.where(manufacturer="maxon")
    s_paper = np.cbrt(maxon.mass_kg / 5282.0)
    y = maxon.stall_torque_Nm / (maxon.mass_kg * G * s_paper)
    assert np.exp(np.mean(np.log(y))) == pytest.approx(11.9, abs=0.05)
    y = maxon.max_cont_torque_Nm / (maxon.mass_kg * G * s_paper)
    assert np.exp(np.mean(np.log(y))) == pytest.approx(0.81, abs=0.005)


@pytest.mark.skipif(not RAW.exists(), reason="raw data folder not available")
def test_gearhead_efficiency_medians_match_the_errata():
    """docs/errata.md#E13: 90/80/75/65/50 % median efficiency for 1-5 stages (GP/GPX)."""
    gears = load_gearheads().where(gear_type=("GP", "GPX"))
    medians = [np.median(gears.efficiency[gears.stages == n]) for n in range(1, 6)]
    np.testing.assert_allclose(medians, [0.90, 0.80, 0.75, 0.65, 0.50])
    with (RAW / "chatzakos2009_reported_values_and_checks.csv").open() as fh:
        rows = {r["symbol"]: r for r in csv.DictReader(fh)}
    assert float(rows["C2"]["value_as_printed"]) == PAPER_FACTORS.c2


def test_factor_sets_by_name():
    assert get_factors("paper") is PAPER_FACTORS
    refit = get_factors("refit")
    assert refit is not PAPER_FACTORS and refit.name == "refit"
    assert refit.tau_stall == pytest.approx(SHIPPED["tau_stall"], rel=2e-4)
    assert refit_factors().c2 == pytest.approx(SHIPPED["c2"], rel=2e-4)
    with pytest.raises(ParameterError, match="did you mean 'refit'"):
        get_factors("refti")


def test_report_over_a_user_catalogue_and_conversions():
    rng = np.random.default_rng(6)
    report = fit_report(synthetic_motors(rng), synthetic_gearheads(rng),
                        pairs=combine(load_motors(), load_gearheads()))  # fmt: skip
    assert report["tau_stall"].factor == pytest.approx(12.0, rel=0.05)
    factors = report.factors("mine")
    assert factors.name == "mine" and factors.omega_g == report["omega_g"].factor
    ds = report.to_xarray()
    assert set(ds["fit"].values) == set(report.names)
    assert report.to_dict()["c1"]["paper"] == 1.4
    with pytest.raises(KeyError):
        report["nope"]


def test_gear_mass_fit_on_pairs():
    pairs = combine()
    ref, exp = fit_gear_mass(pairs)
    assert ref.n == len(pairs)
    # the fitted law passes through the cloud: median residual in log space near 0
    resid = np.log(pairs.unit_mass_increase) - exp.factor * np.log(pairs.reduction / ref.factor)
    assert abs(np.median(resid)) < 0.1


def test_report_over_user_files_without_vendor_columns(tmp_path):
    """A user's motor file with no manufacturer column has no maxon gearhead pairs: the gear
    mass law is then not fitted and the paper's law is kept."""
    rng = np.random.default_rng(7)
    motors = synthetic_motors(rng, n=50)
    path = motors.to_csv(tmp_path / "m.csv")
    text = path.read_text().replace("synthetic", "")
    path.write_text(text)
    report = fit_report(load_motors(path))
    assert "gear_mass_ref" not in report.names
    f = report.factors()
    assert f.gear_mass_ref == PAPER_FACTORS.gear_mass_ref and f.tau_stall != PAPER_FACTORS.tau_stall
