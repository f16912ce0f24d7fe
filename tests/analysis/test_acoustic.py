"""Acoustic-tensor localization analysis against Rudnicki & Rice (1975).

The tangent comes from the material package's return map at a stress state on the cone, with a
linear dilatancy table so that β is known and dμ/dεs = dβ/dεs is a free hardening slope."""
import numpy as np
import pytest
from scipy.optimize import brentq

from fenics_granular.analysis.acoustic import (acoustic_det, hardening_modulus, intermediate_deviator_ratio,
                                               localization, rudnicki_rice)
from fenics_granular.material import Material, TableDilatancy, return_map
from fenics_granular.material.tensors import deviator, elastic_matrix, identity, norm, p_q

MU_L, NU, P0 = 1.15, 0.2, -150e3


def cone_tangent(beta0, slope, s_zz, angle_deg=0.0):
    """Consistent tangent of a tiny plastic step from a state exactly on the cone.

    Principal stresses lie along (x, y) rotated by `angle_deg`; y (before rotation) is most
    compressive and `s_zz` sets the intermediate (out-of-plane) deviator."""
    dil = TableDilatancy((0.0, 1e-4), (beta0, beta0 + slope * 1e-4))
    mat = Material(E=40e6, nu=NU, mu_l=MU_L, mu_u=1.5, rate_star=1.0, dilatancy=dil,
                   model="rate-independent")
    d = np.array([1.0, -1.0 - s_zz, s_zz])
    d -= d.mean()
    mu = beta0 + MU_L
    princ = P0 + (-mu * P0 / (np.sqrt(1.5) * np.linalg.norm(d))) * d
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    R = np.array([[c, -s], [s, c]])
    m2 = R @ np.diag(princ[:2]) @ R.T
    stress = np.array([m2[0, 0], m2[1, 1], princ[2], np.sqrt(2.0) * m2[0, 1]])
    grad_f = np.sqrt(1.5) * deviator(stress) / norm(deviator(stress)) + mu / 3.0 * identity(4)
    up = return_map(mat.law, mat.law.initial_state(1, 4, stress=stress), 1e-10 * grad_f[None],
                    1.0)
    assert up.regime[0] == 1
    return mat, stress, up.tangent


def test_elastic_det_is_isotropic():
    K, G = 40e6 / (3 * 0.6), 40e6 / 2.4
    det = acoustic_det(elastic_matrix(K, G, 4), np.linspace(0, 180, 37))
    assert np.allclose(det, (K + 4 * G / 3) * G, rtol=1e-12)
    # the 3-component in-plane layout gives the same answer
    C3 = elastic_matrix(K, G, 4)[np.ix_([0, 1, 3], [0, 1, 3])]
    assert np.allclose(acoustic_det(C3, [10.0, 70.0]), (K + 4 * G / 3) * G, rtol=1e-12)


@pytest.mark.parametrize("beta0", [0.05, 0.3, 0.6])
@pytest.mark.parametrize("s_zz", [0.0, 0.3, -0.3])
def test_onset_and_angle_match_rudnicki_rice(beta0, s_zz):
    """At the critical hardening det min = 0, and the band sits at θ = 45° + ½ arcsin α."""
    def det_min(slope):
        return localization(cone_tangent(beta0, slope, s_zz)[2])["det_min"][0]

    slope = brentq(det_min, -200.0, 200.0, xtol=1e-12)
    mat, stress, T = cone_tangent(beta0, slope, s_zz)
    N = intermediate_deviator_ratio(stress)
    rr = rudnicki_rice(beta0 + MU_L, beta0, N, NU)
    h = hardening_modulus(p_q(stress)[0], slope) / mat.G
    assert h == pytest.approx(rr["h_crit_over_G"], abs=1e-6)
    loc = localization(T)
    # conjugate pair: θ and 180° − θ from the horizontal (σ3 = x is least compressive)
    assert sorted(loc["inclination_deg"][0]) == pytest.approx([rr["theta_deg"], 180 - rr["theta_deg"]], abs=1e-3)


def test_rotated_principal_axes_rotate_the_band():
    _, _, T0 = cone_tangent(0.3, 0.0, 0.0)
    _, _, T = cone_tangent(0.3, 0.0, 0.0, angle_deg=20.0)
    a0 = np.sort(localization(T0)["inclination_deg"][0])
    a = np.sort(np.mod(localization(T)["inclination_deg"][0] - 20.0, 180.0))
    assert a == pytest.approx(a0, abs=1e-3)


def test_vectorised_over_points_and_sign_of_onset():
    """Harder than critical: det > 0 everywhere; softer: det < 0; both in one call."""
    mats = [cone_tangent(0.3, s, 0.0)[2][0] for s in (-50.0, 50.0)]   # softening, hardening
    loc = localization(np.stack(mats))
    assert loc["det_min"][0] < 0 < loc["det_min"][1]
    assert loc["phi_deg"].shape == (2, 2)


def test_quartic_coefficients_reproduce_det():
    """The five-coefficient form equals det(n·C·n) for an arbitrary non-symmetric tangent."""
    T = np.random.default_rng(0).normal(size=(5, 4, 4))
    phi = np.linspace(0.0, 180.0, 13)
    from fenics_granular.analysis.acoustic import _quartic, det_coefficients
    assert np.allclose(_quartic(det_coefficients(T), phi), acoustic_det(T, phi), rtol=1e-12, atol=1e-12)


def test_elastic_points_have_no_band():
    K, G = 40e6 / (3 * 0.6), 40e6 / 2.4
    loc = localization(np.stack([elastic_matrix(K, G, 4)] * 3), scale=(K + 4 * G / 3) * G)
    assert np.allclose(loc["det_min"], 1.0) and np.isnan(loc["inclination_deg"]).all()
