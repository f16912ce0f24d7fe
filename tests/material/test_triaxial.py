"""Triaxial compression at a material point against the paper's closed forms (§3)."""
import math

import numpy as np
import pytest

from fenics_granular.material import TableDilatancy, triaxial_calibration
from fenics_granular.material.driver import plane_strain, triaxial
from fenics_granular.material.evolution import plane_strain_sin_phi
from fenics_granular.material.tensors import SQRT23, deviator, elastic_matrix, norm


@pytest.fixture(scope="module")
def runs():
    out = {}
    for model in ("rate-dependent", "rate-independent", "no-dilatancy"):
        mat = triaxial_calibration(model)
        out[model] = {r: triaxial(mat.law, axial_rate=r, axial_strain=0.6, n_steps=600)
                      for r in (1e-3, 8.5e-3, 0.1)}
    return out


@pytest.mark.parametrize("rate", [1e-3, 8.5e-3, 0.1])
def test_residual_stress_ratio_is_eq_2_10_at_the_axial_rate(runs, rate):
    # isochoric critical state at constant lateral stress: ε̇s = ε̇a, so -q/p = μ̄(ε̇a)
    h = runs["rate-dependent"][rate]
    expected = triaxial_calibration().mu_bar_law(rate)[0]
    assert abs(h["stress_ratio"][-1] / expected - 1) < 5e-3
    np.testing.assert_allclose(h["rate"][-1], rate, rtol=5e-3)


@pytest.mark.parametrize("rate", [1e-3, 8.5e-3, 0.1])
def test_peak_is_beta_star_plus_mu_bar_near_eps_star(runs, rate):
    h = runs["rate-dependent"][rate]
    mat = triaxial_calibration()
    k = int(np.argmax(h["stress_ratio"]))
    assert abs(h["eps_s"][k] - 0.05) < 0.005
    peak = 0.2 + mat.mu_bar_law(h["rate"][k])[0]
    np.testing.assert_allclose(h["stress_ratio"][k], peak, rtol=2e-3)


def test_plastic_volumetric_strain_tends_to_e_beta_star_eps_star(runs):
    for h in runs["rate-dependent"].values():
        np.testing.assert_allclose(h["eps_v"][-1], 0.2 * 0.05 * math.e, rtol=1e-3)
    # Eq 2.6 increment by increment, dεv = β(εs) dεs, from the strains and stresses alone:
    # Δεp = Δε − C⁻¹Δσ, dεs = √(2/3)‖dev Δεp‖, and β from Eq 2.9 at the summed εs
    h, mat = runs["rate-dependent"][1e-3], triaxial_calibration()
    C = elastic_matrix(mat.K, mat.G, 6)
    d_eps_p = np.diff(h["strain"], axis=0) - np.linalg.solve(C, np.diff(h["stress"], axis=0).T).T
    d_eps_s = SQRT23 * norm(deviator(d_eps_p))
    beta = mat.dilatancy(h["eps_s"][0] + np.cumsum(d_eps_s))[0]
    np.testing.assert_allclose(d_eps_p[:, :3].sum(axis=1), beta * d_eps_s, atol=1e-12)


def test_the_path_is_triaxial_compression_at_the_axial_rate(runs):
    """The driver's path: both lateral stresses held at −25 kPa, the axial strain at rate × t."""
    for model in runs.values():
        for rate, h in model.items():
            np.testing.assert_allclose(h["stress"][:, [0, 2]], -25e3, rtol=1e-9)
            np.testing.assert_allclose(h["axial_strain"], rate * h["time"], rtol=1e-12)
            assert np.all(np.diff(h["time"]) > 0)


def test_rate_independent_has_no_rate_effect(runs):
    ri = runs["rate-independent"]
    finals = [h["stress_ratio"][-1] for h in ri.values()]
    np.testing.assert_allclose(finals, 0.9, rtol=1e-3)
    np.testing.assert_allclose(ri[1e-3]["stress_ratio"], ri[0.1]["stress_ratio"], rtol=1e-9)


def test_no_dilatancy_has_no_softening_and_no_volume_change(runs):
    for rate, h in runs["no-dilatancy"].items():
        assert np.all(np.diff(h["stress_ratio"]) > -1e-9)
        mu_bar = triaxial_calibration().mu_bar_law(rate)[0]
        np.testing.assert_allclose(h["stress_ratio"][-1], mu_bar, rtol=1e-6)
        assert np.abs(h["eps_v"]).max() == 0.0


def test_rate_dependent_strength_rises_with_rate(runs):
    finals = [h["stress_ratio"][-1] for h in runs["rate-dependent"].values()]
    assert finals[0] < finals[1] < finals[2]


def test_local_and_global_newton_budgets(runs):
    for h in runs["rate-dependent"].values():
        assert h["local_iterations"].max() <= 6
        assert h["global_iterations"].mean() <= 6
        assert max(r[-1] for r in h["local_residuals"] if r) <= 1e-12


@pytest.mark.parametrize("beta", [0.0, 0.3])
def test_plane_strain_limit_state_matches_the_closed_form(beta):
    # a long plane-strain path, rate-independent, with constant β (a flat dilatancy table; β = 0
    # is the no-dilatancy cone): μ = μ̄l + β, and the steady flow, εzz held at 0 by the plastic
    # strain alone, stops at σ1/σ3 = (1 + sin φps)/(1 − sin φps) with sin φps(μ, β)
    from dataclasses import replace
    mat = triaxial_calibration("rate-independent")
    mat = replace(mat, mu_u=mat.mu_l, dilatancy=TableDilatancy((0.0, 1.0), (beta, beta)))
    h = plane_strain(mat.law, axial_rate=1.0, axial_strain=0.5, n_steps=200)
    s = plane_strain_sin_phi(mat.mu_l + beta, beta)
    np.testing.assert_allclose(h["sigma1_sigma3"][-1], (1 + s) / (1 - s), rtol=1e-6)
    assert np.abs(h["strain"][:, 2]).max() == 0.0
