"""Infinite slope (§4.1): steady states against Eq 2.10, flow thresholds, the three models,
time-step convergence and the stability bounds of both schemes.  Coarse layers keep it fast."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dataclasses import replace

from fenics_granular.errors import ParameterError
from fenics_granular.material.evolution import TableDilatancy
from fenics_granular.scenes.config import load_scene
from fenics_granular.scenes.slope.report import summarize
from fenics_granular.scenes.slope.schema import SCHEMA
from fenics_granular.scenes.slope.run import simulate as simulate_layer
from fenics_granular.scenes.slope.setup import LAYER, RUN, choose_dt, make_scheme
from fenics_granular.scenes.slope.solver import LayerState
from fenics_granular.tables import read_csv
from figure_check import assert_colour_mapped_lines, assert_curves

ROOT = Path(__file__).resolve().parents[3]
SCENE, MAT = load_scene("slope", SCHEMA)
COARSE = dict(LAYER, n_z=10)
DT = {"implicit": 4e-3, "paper": 2e-3}


def simulate(angle, model="rate-dependent", scheme="implicit", dt=None, t_end=20.0, tol=1e-10, layer=COARSE):
    mat = MAT.with_model(model)
    sch = make_scheme(mat, layer, angle, scheme)
    res = simulate_layer(sch, dt or DT[scheme], t_end, tol)
    return res, summarize(res, mat, sch, layer, sch.dt_bound()), sch


def test_scene_file_holds_the_paper_calibration():
    assert MAT.mu_l == pytest.approx(math.tan(math.radians(19)), rel=1e-15)
    assert MAT.mu_u == pytest.approx(math.tan(math.radians(25)), rel=1e-15)
    assert MAT.dilatancy.beta_star == pytest.approx(math.tan(math.radians(3)), rel=1e-15)
    assert SCENE["layer"]["H"] == pytest.approx(20 * SCENE["layer"]["particle_radius"])


@pytest.mark.parametrize("scheme", ["implicit", "paper"])
@pytest.mark.parametrize("angle", [22.0, 23.5])
def test_steady_state_is_eq_2_10_inverted(angle, scheme):
    res, s, sch = simulate(angle, scheme=scheme)
    tan_t = math.tan(math.radians(angle))
    rate = MAT.mu_bar_law.inverse(tan_t)  # Eq 2.10 inverted at μ̄ = tan θ
    state = res["state"]
    assert s["regime"] == "steady" and s["steady"]
    np.testing.assert_allclose(state.mu, tan_t, rtol=1e-6)            # μ = tan θ in every cell
    np.testing.assert_allclose(state.rate, rate, rtol=1e-6)           # ε̇s uniform and Eq 2.10
    np.testing.assert_allclose(state.v, rate * sch.layer.z, rtol=1e-6, atol=1e-6 * state.v[-1])  # linear
    assert s["surface_velocity_steady"] == pytest.approx(rate * sch.layer.H, rel=1e-6)
    assert s["shear_rate_steady"] == pytest.approx(s["shear_rate_eq2_10"], rel=1e-6)
    if scheme == "implicit":  # the edge stresses themselves: τ/σn = tan θ
        np.testing.assert_allclose(state.tau / sch.layer.sigma_n, tan_t, rtol=1e-6)


@pytest.mark.parametrize("angle", [10.0, 18.9])
def test_no_flow_below_the_angle_of_repose(angle):
    for scheme in ("implicit", "paper"):
        res, s, _ = simulate(angle, scheme=scheme)
        assert s["regime"] == "static"
        assert np.all(res["surface"] == 0.0)


def test_flow_between_19_and_21_6_degrees_arrests():
    """tan θ < μ̄l + β*: the layer starts to flow (β = 0 at rest) but dilatancy stops it."""
    for angle in (19.5, 21.5):
        assert math.tan(math.radians(angle)) < MAT.mu_l + MAT.dilatancy.beta_star
        res, s, _ = simulate(angle)
        assert s["max_surface_velocity"] > 1e-3
        assert s["regime"] == "arrested"


@pytest.mark.parametrize("angle", [26.0, 28.0])
def test_no_steady_state_above_25_degrees(angle):
    """μ̄ < μ̄u, so the layer's momentum grows at least at ρH g cosθ (tanθ − μ̄u − β)."""
    res, s, sch = simulate(angle, t_end=6.0)
    assert not s["steady"] and s["regime"] == "accelerating"
    lay = sch.layer
    beta = res["state"].beta.max()
    k = len(res["time"]) // 2
    gain = (res["mean_velocity"][-1] - res["mean_velocity"][k]) / (res["time"][-1] - res["time"][k])
    bound = lay.g * math.cos(lay.theta) * (math.tan(lay.theta) - MAT.mu_u - beta)
    assert bound > 0 and gain >= 0.999 * bound


def test_no_dilatancy_is_steady_almost_at_once():
    full = simulate(22.0)[1]
    fluid_res, fluid, _ = simulate(22.0, model="no-dilatancy")
    assert fluid["steady"] and full["steady"]
    assert fluid["surface_velocity_steady"] == pytest.approx(full["surface_velocity_steady"], rel=1e-6)
    ratio = fluid["time_to_steady"] / full["time_to_steady"]
    print(f"time to steady at 22°: full {full['time_to_steady']:.3g} s, no dilatancy "
          f"{fluid['time_to_steady']:.3g} s (ratio {ratio:.3f})")
    assert ratio < 0.3
    # without dilatancy no solid-like phase: the surface velocity rises monotonically
    assert np.all(np.diff(fluid_res["surface"]) >= -1e-12)


def test_rate_independent_never_steady_plug_slides_on_base():
    """μ̄ = μ̄l: once the base cell's dilatancy is spent, the rigid plug above it slides with
    acceleration g cosθ (tanθ − μ̄l) (the moving mass and the base cell's σn both stop h/2
    above the base, so the discrete layer gives this exactly).  Every cell above is then exactly
    at its cap, a degenerate state: which of them also slides is decided by round-off."""
    res, s, sch = simulate(22.0, model="rate-independent", t_end=6.0)
    assert not s["steady"] and s["regime"] == "accelerating"
    lay = sch.layer
    expected = lay.g * math.cos(lay.theta) * (math.tan(lay.theta) - MAT.mu_l)
    assert s["final_surface_acceleration"] == pytest.approx(expected, rel=1e-6)
    assert res["state"].rate[0] > 0 and np.count_nonzero(res["state"].rate) <= lay.n_z // 2  # localised


@pytest.mark.parametrize("scheme", ["implicit", "paper"])
def test_time_step_convergence_first_order(scheme):
    """Both schemes are first order in Δt (backward/forward Euler with β lagged)."""
    dts = np.array([4e-3, 2e-3, 1e-3, 5e-4]) * (0.5 if scheme == "paper" else 1.0)
    vs = np.array([simulate(23.0, scheme=scheme, dt=dt, t_end=1.5, tol=0.0)[0]["surface"][-1] for dt in dts])
    diffs = np.abs(np.diff(vs))
    orders = np.log2(diffs[:-1] / diffs[1:])
    print(f"{scheme}: surface velocity at 1.5 s {vs}, observed orders {orders}")
    np.testing.assert_allclose(orders, 1.0, atol=0.15)


@pytest.mark.parametrize("scheme", ["implicit", "paper"])
def test_dt_above_the_stability_bound_is_refused(scheme, tmp_path):
    sch = make_scheme(MAT, COARSE, 23.0, scheme)
    bound = sch.dt_bound()
    dt = 1.5 * bound
    with pytest.raises(ParameterError, match=rf"dt = {dt!r}.*<= {bound:.6g} s"):
        choose_dt(sch, dict(RUN, dt=dt))
    assert choose_dt(sch, dict(RUN, dt=0.9 * bound))[0] == 0.9 * bound
    proc = subprocess.run([sys.executable, "-m", "fenics_granular", "slope", "--angle", "23", "--n-z", "10",
                           "--scheme", scheme, "--dt", repr(dt), "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and f"dt = {dt!r}" in proc.stderr and "stability bound" in proc.stderr


def _flowing_state(sch, rate, eps_s):
    lay = sch.layer
    n = lay.n_z
    s = LayerState(0.0, rate * lay.z, np.full(n, eps_s), np.full(n, rate), np.zeros(n), np.zeros(n),
                   np.zeros(n))
    return s


def _growth(sch, state, perturb, dt, steps):
    """Amplification of a velocity perturbation after `steps` steps (difference of two runs)."""
    a, b = state, LayerState(**{**state.__dict__, "v": state.v + perturb})
    for _ in range(steps):
        a, b = sch.next_state(a, dt), sch.next_state(b, dt)
    return np.abs(b.v - a.v).max() / np.abs(perturb).max()


def _step_jacobian(sch, state, dt, rel=1e-7):
    """One-step amplification matrix d(v, εs)^{n+1}/d(v, εs)^n by central differences."""
    n = sch.layer.n_z
    pack = lambda s: np.concatenate((s.v[1:], s.eps_s))  # noqa: E731
    x0 = pack(state)
    cols = []
    for i in range(2 * n):
        d = rel * max(abs(x0[i]), np.abs(x0[:n]).max() if i < n else 1.0)
        plus, minus = x0.copy(), x0.copy()
        plus[i] += d
        minus[i] -= d
        out = [pack(sch.next_state(LayerState(**{**state.__dict__, "v": np.concatenate(([0.0], x[:n])),
                                           "eps_s": x[n:]}), dt)) for x in (plus, minus)]
        cols.append((out[0] - out[1]) / (2 * d))
    return np.array(cols).T


def test_implicit_bound_is_sharp_for_the_explicit_dilatancy_spring():
    """Rate-independent layer (no viscous damping) with a constant hardening slope dβ/dεs = c,
    sliding in every cell: the explicit β term makes the step symplectic Euler on the spring
    K = σn c/h, so the step's spectral radius is 1 below Δt = 2/√λmax(M⁻¹K) and, above, the
    root of λ² − (2 − Δt² λmax) λ + 1 = 0 (finite-difference Jacobian of the real step)."""
    c = 0.1
    mat = replace(MAT, model="rate-independent", dilatancy=TableDilatancy((0.0, 10.0), (0.0, 10.0 * c)))
    angle = math.degrees(math.atan(MAT.mu_l + 0.05))  # accelerating: every cell keeps sliding
    sch = make_scheme(mat, COARSE, angle, "implicit")
    lay = sch.layer
    bound = sch.dt_bound()
    k = lay.sigma_n * c / lay.h
    stiff = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    lam = np.linalg.eigvalsh(stiff / np.sqrt(np.outer(lay.mass, lay.mass))).max()
    assert bound == pytest.approx(2 / math.sqrt(lam), rel=1e-12)
    state = _flowing_state(sch, 1.0, 0.5)
    state.tau = lay.sigma_n * (MAT.mu_l + c * 0.5)  # every cell at its cap: sliding
    radius = {f: np.abs(np.linalg.eigvals(_step_jacobian(sch, state, f * bound))).max() for f in (0.95, 1.05)}
    a = 1.05**2 * 4.0
    expected = ((a - 2) + math.sqrt((a - 2) ** 2 - 4)) / 2
    print(f"spectral radius of the step: {radius[0.95]:.6f} at 0.95 x bound, {radius[1.05]:.6f} at 1.05 x "
          f"(symplectic Euler: {expected:.6f})")
    assert radius[0.95] == pytest.approx(1.0, abs=1e-5)
    assert radius[1.05] == pytest.approx(expected, rel=1e-5)


def test_paper_scheme_linear_stability_limit_comes_from_dmu_bar_drate():
    """Perturb the top node of a steady layer: the top cell's rate error is multiplied by
    1 − Δt g cosθ μ̄'(ε̇s)/h per step, so it decays below 2h/(g cosθ μ̄') and grows above."""
    sch = make_scheme(MAT, COARSE, 23.0, "paper")
    lay = sch.layer
    rate = MAT.mu_bar_law.inverse(math.tan(lay.theta))
    state = _flowing_state(sch, rate, 100 * MAT.dilatancy.eps_star)  # β spent
    limit = 2 * lay.h / (lay.g * math.cos(lay.theta) * MAT.mu_bar_law(rate)[1])
    assert sch.dt_bound() < limit  # the enforced bound is the conservative b <= 1 at ε̇s = 0
    perturb = np.zeros(lay.n_z + 1)
    perturb[-1] = 1e-8 * state.v[-1]
    assert _growth(sch, state, perturb, 0.95 * limit, 60) < 0.01
    assert _growth(sch, state, perturb, 1.05 * limit, 60) > 100.0


def test_cli_writes_outputs_and_figures(tmp_path):
    cmd = [sys.executable, "-m", "fenics_granular", "slope", "--figures", "--angles", "22", "24",
           "--n-z", "6", "--t-end", "2", "--dt", "0.01", "--rate-star", "2.0", "--out", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert_colour_mapped_lines(tmp_path / "fig10_profiles.png")     # profiles coloured by time
    assert_curves(tmp_path / "fig11_surface_velocity.png", 2)      # the two angles
    assert_curves(tmp_path / "fig12_models.png", 2)                # the full model and the other one, per panel
    s = json.loads((tmp_path / "theta_22" / "summary.json").read_text())
    for key in ("steady", "surface_velocity_steady", "shear_rate_steady", "mu_at_steady", "tan_theta",
                "time_to_steady", "layer_height"):
        assert key in s
    assert s["params"]["rate_star"] == 2.0 and s["params"]["n_z"] == 6
    assert set(s["params"]) >= {"mu_l", "mu_u", "rate_star", "beta_star", "eps_star"}
    prof = read_csv(tmp_path / "theta_22" / "profiles.csv")
    surf = read_csv(tmp_path / "theta_22" / "surface.csv")
    assert list(prof) == ["time", "z", "velocity"] and list(surf) == ["time", "surface_velocity"]
    assert prof["z"].max() == pytest.approx(0.024)
    assert surf["surface_velocity"][-1] == pytest.approx(s["final_surface_velocity"])
    both = json.loads((tmp_path / "summary.json").read_text())
    assert set(both["fig12"]) == {"rate-dependent", "rate-independent", "no-dilatancy"}


@pytest.mark.parametrize("argv", [
    ["slope", "--angle", "23", "--n-z", "6", "--t-end", "1"],
    ["calibrate", "--data", str(ROOT / "fenics_granular" / "scenes" / "calibration" / "calibrate_dem.toml")]])
def test_slope_and_calibrate_never_import_dolfinx(argv, tmp_path):
    argv = argv + ["--out", str(tmp_path)]
    code = ("import sys; from fenics_granular.cli import main; "
            f"rc = main({argv!r}); "
            "bad = [m for m in ('dolfinx', 'gmsh', 'petsc4py', 'ufl') if m in sys.modules]; "
            "assert rc == 0 and not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
