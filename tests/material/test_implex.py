"""IMPL-EX (`material.Implex`) at material points: its tangent is the derivative of its explicit
stress; in steady flow its explicit stress is the backward-Euler one; a commit takes the implicit
state; and what it refuses, it names."""
import numpy as np
import pytest

from fenics_granular.material import (Implex, Material, ParameterError, TableDilatancy,
                                      triaxial_calibration)
from fenics_granular.material.driver import plane_strain
from fenics_granular.material.mises import MisesLaw

S0 = np.array([-105e3, -210e3, -105e3, 0.0])


def flat_cone(beta=0.3):
    """Rate-independent cone with constant β (a flat table): a plane-strain path ends in steady
    flow."""
    mat = triaxial_calibration("rate-independent")
    return Material(E=mat.E, nu=mat.nu, mu_l=mat.mu_l, mu_u=mat.mu_l, rate_star=1.0,
                    dilatancy=TableDilatancy((0.0, 1.0), (beta, beta)), model="rate-independent")


def replay(law, strains, dt):
    """The committed states of `law` along `strains` (rows), one step each."""
    state = law.initial_state(1, 4, S0)
    for e in strains:
        state.commit(law.evaluate(e[None], state, dt))
    return state


@pytest.fixture(scope="module")
def path():
    mat = flat_cone()
    h = plane_strain(mat.law, sigma_lateral=S0[0], sigma_axial0=S0[1], axial_rate=1.0,
                     axial_strain=0.5, n_steps=250)
    return mat, h["strain"], 0.5 / 250


def test_the_explicit_stress_tends_to_the_implicit_one_in_steady_flow(path):
    """Along the path Δλ settles to its steady value (σ1/σ3 at the plane-strain limit): the gap
    ‖σ̃ − σ‖/‖σ‖ falls from 10⁻³ (the flow developing) to round-off (Δλ constant)."""
    mat, strain, dt = path
    law, gaps = mat.law, []
    state = law.initial_state(1, 4, S0)
    for k, e in enumerate(strain):
        implicit = law.evaluate(e[None], state, dt)
        if k in (10, 40, 160, len(strain) - 1):
            implex = Implex(law).evaluate(e[None], state, dt)
            gap = np.abs(implex.stress - implicit.stress).max()
            gaps.append(gap / np.abs(implicit.stress).max())
        state.commit(implicit)
    assert implicit.regime[0] == 1 and gaps[0] > 1e-3                    # flowing on the cone
    assert all(b < a / 10 for a, b in zip(gaps, gaps[1:])) and gaps[-1] <= 1e-9, gaps


def test_tangent_is_the_derivative_of_the_explicit_stress(path):
    mat, strain, dt = path
    law = Implex(mat.law)
    state = replay(mat.law, strain[:40], dt)
    e = strain[40:41] + np.array([[1e-4, -2e-4, 0.0, 3e-4]])          # off the path: shear too
    r = law.evaluate(e, state, dt)
    assert not r.degenerate[0] and state.rate[0] > 0
    h, fd = 1e-8, np.empty((4, 4))
    for j in range(4):
        d = np.zeros((1, 4))
        d[0, j] = h
        up, down = (law.evaluate(x, state, dt).stress for x in (e + d, e - d))
        fd[:, j] = (up - down)[0] / (2 * h)
    assert np.abs(r.tangent[0] - fd).max() <= 1e-6 * np.abs(fd).max()
    assert np.allclose(r.tangent[0], r.tangent[0].T)                   # symmetric
    assert np.linalg.eigvalsh(r.tangent[0]).min() > 0                  # positive definite


def test_commit_takes_the_implicit_state_and_fields(path):
    mat, strain, dt = path
    law = Implex(mat.law)
    b = replay(mat.law, strain[:30], dt)                 # the backward-Euler run's state
    a = law.initial_state(1, 4, S0)                       # the same, as an Implex state
    a.assign(b.arrays())
    response = law.evaluate(strain[30:31], a, dt)
    implicit = mat.law.evaluate(strain[30:31], b, dt)
    fields = law.fields(response)
    assert fields["implex_gap"][0] > 0 and fields["regime"][0] == 1
    np.testing.assert_array_equal(law.material_tangent(response), implicit.tangent)
    a.commit(response)
    b.commit(implicit)
    for k, v in b.arrays().items():
        np.testing.assert_array_equal(a.arrays()[k], v, err_msg=k)


def test_follow_loading_scales_the_extrapolation(path):
    """Δλ̃ = Δλn × the data ratio: half the last increment at dt = 1 extrapolates as the rate
    over dt = 1/2 does (for this rate-independent cone dt enters only there); no ratio (None, or
    0 for unchanged data) falls back on the material's time, Δλ̃ = ε̇s,n dt."""
    mat, strain, dt = path
    law, state = Implex(mat.law), replay(mat.law, strain[:20], dt)
    e = strain[20:21]
    law.follow_loading(0.5, dt, dt)
    half = law.evaluate(e, state, dt).stress
    law.follow_loading(None, dt, dt)
    assert law.scale == 1.0
    np.testing.assert_allclose(half, law.evaluate(e, state, dt / 2).stress, rtol=1e-14)
    assert np.abs(half - law.evaluate(e, state, dt).stress).max() > 1e-3 * np.abs(half).max()
    law.follow_loading(0.0, 2.0, 1.0)
    assert law.scale == 1.0


def test_what_implex_refuses_is_named():
    with pytest.raises(ParameterError, match="law = .*Implex"):
        Implex(MisesLaw(E=1e6, nu=0.3, sigma_y=1e3))
    law = Implex(flat_cone().law)
    state = law.initial_state(1, 4, S0)
    with pytest.raises(ParameterError, match="dt = 0"):
        law.evaluate(np.zeros((1, 4)), state, 0.0)
    with pytest.raises(ParameterError, match="strain is not finite"):
        law.evaluate(np.full((1, 4), np.nan), state, 1.0)


def test_a_failed_implicit_map_is_the_responses_failure(path, monkeypatch):
    """The problem reads `failed` at every evaluation and cuts the step: it must be the implicit
    map's count (the state commit would take), not the explicit stage's (which cannot fail)."""
    mat, strain, dt = path
    law = Implex(mat.law)
    state = replay(mat.law, strain[:20], dt)
    assert law.evaluate(strain[20:21], state, dt).failed == 0
    evaluate = type(mat.law).evaluate

    def failing(self, *args, **kwargs):
        upd = evaluate(self, *args, **kwargs)
        upd.failed = 1
        return upd

    monkeypatch.setattr(type(mat.law), "evaluate", failing)
    assert law.evaluate(strain[20:21], state, dt).failed == 1
