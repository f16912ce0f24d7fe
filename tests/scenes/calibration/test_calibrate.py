"""Calibration (§3.1): Eq 2.10 and Eq 2.9 fits recover known parameters from synthetic data
within the scatter the noise implies; the paper's two DEM points with the bounds fixed."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.material.driver import triaxial
from fenics_granular.errors import ParameterError
from fenics_granular.material.evolution import ResidualFriction
from fenics_granular.material.params import triaxial_calibration
from fenics_granular.scenes.calibration.data import load_data
from fenics_granular.scenes.calibration.fit import fit_dilatancy, fit_residual_friction
from fenics_granular.scenes.calibration.run import calibrate
from figure_check import assert_curves

ROOT = Path(__file__).resolve().parents[3]
DEM = ROOT / "fenics_granular" / "scenes" / "calibration" / "calibrate_dem.toml"
TRUE = {"mu_l": 0.9, "mu_u": 1.6, "rate_star": 0.0085}
RATES = np.logspace(-4, 0, 9)


def eq210(rates, p):
    return ResidualFriction(p["mu_l"], p["mu_u"], p["rate_star"])(rates)[0]


def jacobian(f, p, names, rel=1e-6):
    """Central-difference Jacobian of f(params) w.r.t. `names` (independent of the fit code)."""
    cols = []
    for k in names:
        d = rel * abs(p[k])
        cols.append((f({**p, k: p[k] + d}) - f({**p, k: p[k] - d})) / (2 * d))
    return np.column_stack(cols)


def test_eq210_fit_scatter_matches_the_noise():
    """60 noisy copies (σ = 0.005): every fit within 5 σ_θ of the truth, the sample spread and
    the reported standard errors close to the linearised σ_θ = σ √diag((JᵀJ)⁻¹)."""
    sigma, names = 0.005, list(TRUE)
    j = jacobian(lambda p: eq210(RATES, p), TRUE, names)
    theory = sigma * np.sqrt(np.diag(np.linalg.inv(j.T @ j)))
    rng = np.random.default_rng(7)
    fits, reported = [], []
    for _ in range(60):
        fit = fit_residual_friction(RATES, eq210(RATES, TRUE) + sigma * rng.standard_normal(len(RATES)))
        fits.append([fit["params"][k] for k in names])
        reported.append([fit["std_errors"][k] for k in names])
    err = np.array(fits) - np.array([TRUE[k] for k in names])
    assert np.all(np.abs(err) < 5 * theory)
    np.testing.assert_allclose(err.std(axis=0) / theory, 1.0, atol=0.35)
    np.testing.assert_allclose(np.mean(reported, axis=0) / theory, 1.0, atol=0.3)
    assert np.all(np.abs(err.mean(axis=0)) < 4 * theory / math.sqrt(len(fits)))  # no bias


@pytest.mark.parametrize("fixed", [(), ("mu_l",), ("mu_u",), ("rate_star",), ("mu_l", "mu_u")])
def test_eq210_exact_data_recovered_with_any_parameter_fixed(fixed):
    fit = fit_residual_friction(RATES[:4], eq210(RATES[:4], TRUE), {k: TRUE[k] for k in fixed})
    assert fit["fixed"] == sorted(fixed)
    for k, v in TRUE.items():
        assert fit["params"][k] == pytest.approx(v, rel=1e-8)
    assert fit["rms"] < 1e-10


def test_paper_dem_points_with_fixed_bounds():
    """μ̄ = 1.05 at 0.002 /s and 1.5 at 0.04 /s, μ̄l = 0.9, μ̄u = 1.6: each point alone gives
    ε̇s* = ε̇s (μ̄u − μ̄)/(μ̄ − μ̄l); least squares lies between, at a stationary SSE."""
    data = load_data(DEM)
    report = calibrate(data, data["fix"])
    fit = report["residual_friction"]
    rates, mu_bar = data["residual"]
    points = rates * (1.6 - mu_bar) / (mu_bar - 0.9)
    np.testing.assert_allclose(fit["point_rate_star"], points, rtol=1e-14)
    r = fit["params"]["rate_star"]
    assert points.min() < r < points.max()
    sse = lambda q: float(np.sum((mu_bar - eq210(rates, {**TRUE, "rate_star": q})) ** 2))  # noqa: E731
    assert abs(sse(r * (1 + 1e-4)) - sse(r * (1 - 1e-4))) / (2e-4 * sse(r)) < 1e-4
    ref = fit["reference"]
    np.testing.assert_allclose(ref["residuals"], mu_bar - eq210(rates, {**TRUE, "rate_star": 0.0085}), rtol=1e-12)
    assert fit["rms"] < ref["rms"]
    print(f"DEM points, bounds 0.9/1.6 fixed: fitted rate_star = {r:.6g} /s (paper 0.0085; single points "
          f"{points[0]:.6g}, {points[1]:.6g}); residuals {np.round(fit['residuals'], 5)} vs the paper's "
          f"{np.round(ref['residuals'], 5)}")


def test_more_free_parameters_than_points_refused():
    with pytest.raises(ParameterError, match="--fix"):
        fit_residual_friction([0.002, 0.04], [1.05, 1.5])


def eps_v_closed_form(eps_s, beta_star, eps_star):
    """Eq 2.6 integrated with Eq 2.9: εv = β* εs* e [1 − (1 + x) e^{−x}], x = εs/εs*."""
    x = eps_s / eps_star
    return beta_star * eps_star * math.e * (1 - (1 + x) * np.exp(-x))


def test_dilatancy_slope_method_is_second_order_in_the_strain_step():
    errors = []
    for n in (51, 101, 201):
        es = np.linspace(0.0, 0.4, n)
        p = fit_dilatancy([(es, eps_v_closed_form(es, 0.2, 0.05))])["params"]
        errors.append([p["beta_star"] / 0.2 - 1, p["eps_star"] / 0.05 - 1])
    errors = np.abs(np.array(errors))
    orders = np.log2(errors[:-1] / errors[1:])
    print(f"Eq 2.9 from dεv/dεs: relative errors {errors.tolist()}, orders {orders.tolist()}")
    np.testing.assert_allclose(orders, 2.0, atol=0.2)
    exact = fit_dilatancy([(es, eps_v_closed_form(es, 0.2, 0.05))], method="integral")["params"]
    assert exact["beta_star"] == pytest.approx(0.2, rel=1e-9) and exact["eps_star"] == pytest.approx(0.05, rel=1e-9)


@pytest.mark.parametrize("method", ["slope", "integral"])
def test_dilatancy_fit_with_noise_within_propagated_scatter(method):
    """Noise σ on εv: for `slope` it passes through the finite-difference operator D, so the
    parameter covariance is σ² G D Dᵀ Gᵀ, G = (JᵀJ)⁻¹Jᵀ (J: Jacobian of the fitted samples)."""
    sigma, es = 2e-5, np.linspace(0.0, 0.4, 201)
    true = {"beta_star": 0.2, "eps_star": 0.05}
    x = lambda p: es / p["eps_star"]  # noqa: E731
    if method == "slope":
        model = lambda p: p["beta_star"] * x(p) * np.exp(1 - x(p))  # noqa: E731
        d_op = np.array([np.gradient(col, es, edge_order=2) for col in np.eye(len(es))]).T
    else:
        model = lambda p: eps_v_closed_form(es, p["beta_star"], p["eps_star"])  # noqa: E731
        d_op = np.eye(len(es))
    j = jacobian(model, true, list(true))
    g = np.linalg.solve(j.T @ j, j.T)
    scatter = sigma * np.sqrt(np.diag(g @ d_op @ d_op.T @ g.T))
    bias = fit_dilatancy([(es, eps_v_closed_form(es, **true))], method=method)["params"]
    rng = np.random.default_rng(3)
    for _ in range(10):
        noisy = eps_v_closed_form(es, **true) + sigma * rng.standard_normal(len(es))
        p = fit_dilatancy([(es, noisy)], method=method)["params"]
        for i, k in enumerate(true):
            assert abs(p[k] - bias[k]) < 5 * scatter[i], (k, p[k], bias[k], scatter[i])


def test_end_to_end_from_the_material_driver():
    """Triaxial paths of the §3 material at three rates: the fits give back its Eq 2.10 and
    Eq 2.9 parameters (residual ratio at εa = 0.8, where β < 1e-6)."""
    mat = triaxial_calibration()
    rates, mu_bar, curves = [], [], []
    for rate in (0.002, 0.0085, 0.04):
        h = triaxial(mat.law, confining=25e3, axial_rate=rate, axial_strain=0.8, n_steps=320)
        rates.append(h["rate"][-1])
        mu_bar.append(h["stress_ratio"][-1])
        es, first = np.unique(h["eps_s"], return_index=True)  # elastic steps repeat εs = 0
        curves.append((es, h["eps_v"][first]))
    fit = fit_residual_friction(rates, mu_bar)
    for k, v in TRUE.items():
        assert fit["params"][k] == pytest.approx(v, rel=1e-4)
    dil = fit_dilatancy(curves)["params"]
    assert dil["beta_star"] == pytest.approx(0.2, rel=0.02) and dil["eps_star"] == pytest.approx(0.05, rel=0.02)


def test_cli_tables_json_plot_and_flags(tmp_path):
    cmd = [sys.executable, "-m", "fenics_granular", "calibrate", "--data", str(DEM), "--out", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "rate_star" in proc.stdout and "reference residual" in proc.stdout
    report = json.loads((tmp_path / "calibration.json").read_text())
    assert report["residual_friction"]["free"] == ["rate_star"]
    assert_curves(tmp_path / "calibration.png", 2)        # the fit and the reference curve
    # releasing mu_u leaves two free parameters for two points: an exact fit
    proc = subprocess.run(cmd + ["--free", "mu_u"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    fit = json.loads((tmp_path / "calibration.json").read_text())["residual_friction"]
    assert fit["free"] == ["mu_u", "rate_star"] and max(map(abs, fit["residuals"])) < 1e-10
    proc = subprocess.run(cmd + ["--fix", "bogus=1"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--fix" in proc.stderr
