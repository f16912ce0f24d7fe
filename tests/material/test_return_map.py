"""Closed-form properties of the backward-Euler cone/apex return."""
import numpy as np
import pytest

from fenics_granular.material import (APEX, CONE, ELASTIC, MODELS, Material, ParameterError,
                                      PeakDilatancy, return_map)
from fenics_granular.material.tensors import (SQRT23, SQRT32, deviator, elastic_matrix, identity,
                                              norm, p_q)

MAT = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
               dilatancy=PeakDilatancy(0.27, 0.02))
LAW = MAT.law


def compressed(n, ncomp=6, seed=0):
    rng = np.random.default_rng(seed)
    st = LAW.initial_state(n, ncomp, stress=np.r_[[-1e5] * 3, [0.0] * (ncomp - 3)])
    st.eps_s[:] = rng.uniform(0, 0.1, n)
    strain = rng.normal(0, 3e-3, (n, ncomp))
    return st, strain


def test_cone_points_satisfy_yield_and_flow_rule():
    st, strain = compressed(4000)
    dt = 0.02
    u = return_map(LAW, st, strain, dt)
    c = u.regime == CONE
    assert c.sum() > 1000
    p, q = p_q(u.stress[c])
    dl = u.eps_s[c] - st.eps_s[c]
    beta = MAT.dilatancy(u.eps_s[c])[0]
    mu = beta + MAT.mu_bar_law(dl / dt)[0]
    np.testing.assert_allclose(q + mu * p, 0.0, atol=1e-10 * np.abs(p).max())
    np.testing.assert_allclose(u.beta[c], beta)
    # plastic strain increment = Δλ (β/3 1 + √(3/2) n̂), n̂ ∥ dev σ
    C = elastic_matrix(MAT.K, MAT.G, 6)
    deps_p = (strain - st.strain)[c] - np.linalg.solve(C, (u.stress - st.stress)[c].T).T
    s = deviator(u.stress[c])
    flow = beta[:, None] / 3 * identity(6) + SQRT32 * s / norm(s)[:, None]
    np.testing.assert_allclose(deps_p, dl[:, None] * flow, atol=1e-12)
    np.testing.assert_allclose(u.eps_v[c] - st.eps_v[c], beta * dl, atol=1e-15)
    np.testing.assert_allclose(u.rate[c], dl / dt)


def test_local_newton_converges_quadratically_below_1e12():
    st, strain = compressed(4000, seed=3)
    u = return_map(LAW, st, strain, 1e-3)
    assert u.ok and u.iterations.max() <= 6
    r = np.array(u.residuals)
    assert r[-1] <= 1e-12
    tail = r[(r > 1e-14) & (r < 1e-2)]
    ratios = np.log(tail[1:]) / np.log(tail[:-1])
    assert ratios.max() > 1.8, r


def test_apex_returns_zero_stress_without_nan():
    n = 6
    st = LAW.initial_state(n, 6)
    strain = np.zeros((n, 6))
    strain[1, :3] = 1e-3                       # pure tension from zero stress
    strain[2] = [1e-3, -1e-4, 0, 0, 0, 1e-4]   # tension with shear
    st.stress[3, :3] = -1e3                     # confined point pulled into tension
    strain[3, :3] = 1e-3
    st.stress[4, :3] = -1e3                     # zero increment at a confined point
    u = return_map(LAW, st, strain, 0.1)
    assert np.isfinite(u.stress).all() and np.isfinite(u.tangent).all()
    assert list(u.regime) == [ELASTIC, APEX, APEX, APEX, ELASTIC, ELASTIC]
    assert np.all(u.stress[1:4] == 0.0) and np.all(u.tangent[1:4] == 0.0)
    np.testing.assert_allclose(u.eps_v[1], 3e-3)  # all trial elastic strain becomes plastic
    # ... so εs grows by the plastic shear strain √(2/3)‖dev Δε‖ of the whole increment
    d_eps_s = SQRT23 * norm(deviator(strain[2]))
    np.testing.assert_allclose(u.eps_s[2] - st.eps_s[2], d_eps_s, rtol=1e-12)
    assert u.eps_s[2] > 0
    np.testing.assert_array_equal(u.stress[4], st.stress[4])


def test_vectorised_equals_point_by_point():
    st, strain = compressed(50, seed=5)
    u = return_map(LAW, st, strain, 0.01)
    for i in range(0, 50, 7):
        one = st.take(slice(i, i + 1))
        ui = return_map(LAW, one, strain[i:i + 1], 0.01)
        np.testing.assert_allclose(ui.stress[0], u.stress[i], rtol=1e-13, atol=1e-9)
        np.testing.assert_allclose(ui.tangent[0], u.tangent[i], rtol=1e-12, atol=1e-6)


def test_commit_only_on_request():
    st, strain = compressed(10)
    before = st.copy()
    u = return_map(LAW, st, strain, 0.01)
    np.testing.assert_array_equal(st.stress, before.stress)
    st.commit(u)
    np.testing.assert_array_equal(st.stress, u.stress)


def test_non_finite_strain_and_bad_dt_are_refused():
    st, strain = compressed(5)
    strain[2, 1] = np.nan
    with pytest.raises(ParameterError, match="strain is not finite.*index 2"):
        return_map(LAW, st, strain, 0.1)
    with pytest.raises(ParameterError, match="dt = 0"):
        return_map(LAW, st, np.zeros((5, 6)), 0.0)


def test_the_return_map_takes_a_granular_law_not_a_material():
    """One input type: a `Material` is refused by name (its `.law` is the one to pass), and
    each of `MODELS` is the model of the law class its Material builds."""
    st, strain = compressed(5)
    with pytest.raises(ParameterError, match="law = 'Material' is not allowed.*GranularLaw"):
        return_map(MAT, st, strain, 0.1)
    assert tuple(type(MAT.with_model(m).law).model for m in MODELS) == MODELS


@pytest.mark.parametrize("old_rate", [0.0, 10.0])
def test_a_trial_beyond_the_static_cone_flows_whatever_the_last_rate(old_rate):
    """At Δλ = 0 the rate is 0, so the yield test is q + (β + μ̄l) p at the trial state: a point
    that flowed fast in the last step (μ̄(10/s) = 1.47 > μ̄l = 1.15) and whose trial lies 0.05|p|
    beyond the static cone must flow back onto the cone of its new rate."""
    p0, beta = -1e5, 0.27                            # β(εs*) = β* at εs = εs* = 0.02
    st = LAW.initial_state(1, 6, stress=np.r_[[p0] * 3, [0.0] * 3])
    st.eps_s[:], st.rate[:] = 0.02, old_rate
    q_tr = (beta + MAT.mu_l + 0.05) * -p0            # inside the cone of μ̄(old rate) at 10/s
    strain = np.zeros((1, 6))
    strain[0, :2] = np.array([1.0, -1.0]) * q_tr / (2.0 * np.sqrt(3.0) * MAT.G)
    u = return_map(LAW, st, strain, 0.01)
    assert u.regime[0] == CONE and u.eps_s[0] > 0.02
    p, q = p_q(u.stress)
    mu = MAT.dilatancy(u.eps_s)[0] + MAT.mu_bar_law(u.rate)[0]
    np.testing.assert_allclose(q + mu * p, 0.0, atol=1e-10 * abs(p0))
