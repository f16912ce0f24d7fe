"""The gradient friction law (material.gradient): its coupling blocks against central finite
differences, the local law where ε̄ = εs, the closed-form zone width and the refusals."""
import math

import numpy as np
import pytest

from fenics_granular.errors import ParameterError
from fenics_granular.material.coupling import long_wave_tangent
from fenics_granular.material.gradient import GradientLaw, width_from_slope, zone_width
from fenics_granular.material.granular import return_map
from fenics_granular.material.mises import MisesLaw
from fenics_granular.material.return_map import APEX, CONE

from test_tangent import MATERIALS, random_states

H = 1e-8


def evaluate(law, st, strain, ebar):
    return law.evaluate(strain, st, 0.05, nonlocal_value=ebar)


@pytest.mark.parametrize("name", MATERIALS)
def test_coupling_blocks_match_central_differences(name):
    """dσ/dε (at fixed ε̄), dσ/dε̄, dεs/dε and dεs/dε̄ on the cone, to 1e-6 (measured 2e-9):
    the four blocks of the problem's Jacobian."""
    mat = MATERIALS[name]
    rng = np.random.default_rng(3)
    st, strain = random_states(mat, 2000, 4, rng)
    law = GradientLaw(mat.law, 0.005, 8.0)
    ebar = st.eps_s + rng.normal(0, 0.01, len(st.eps_s))
    upd = evaluate(law, st, strain, ebar)
    c = upd.coupling
    hi, lo = (evaluate(law, st, strain, ebar + s) for s in (H, -H))
    cone = (hi.regime == CONE) & (lo.regime == CONE) & (upd.regime == CONE)
    assert cone.sum() > 300
    fd_sig, fd_src = (hi.stress - lo.stress) / (2 * H), (hi.eps_s - lo.eps_s) / (2 * H)
    assert np.abs(fd_sig - c["d_stress_d_nonlocal"])[cone].max() < 1e-6 * mat.E
    assert np.abs(fd_src - c["d_source_d_nonlocal"])[cone].max() < 1e-6
    for j in range(4):
        e = np.zeros(4)
        e[j] = H
        up, dn = evaluate(law, st, strain + e, ebar), evaluate(law, st, strain - e, ebar)
        ok = cone & (up.regime == CONE) & (dn.regime == CONE)
        d_sig = (up.stress - dn.stress) / (2 * H) - upd.tangent[:, :, j]
        d_src = (up.eps_s - dn.eps_s) / (2 * H) - c["d_source_d_strain"][:, j]
        assert np.abs(d_sig[ok]).max() < 1e-6 * mat.E
        assert np.abs(d_src[ok]).max() < 1e-6
    assert np.array_equal(c["source"], upd.eps_s)


@pytest.mark.parametrize("name", MATERIALS)
def test_local_law_where_the_field_equals_the_local_strain(name):
    """ε̄ = εs (a uniform state) leaves no gradient friction: the local law's stress and
    history to round-off, whatever g (measured: stress 1.3e-14 E, εs 1.7e-14, rate [1/s]
    3.3e-13, μ̄ 9.5e-13: the local Newton's 1e-12 tolerance; asserted at 1e-11)."""
    mat = MATERIALS[name]
    st, strain = random_states(mat, 2000, 4, np.random.default_rng(5))
    local = return_map(mat.law, st, strain, 0.05)
    upd = evaluate(GradientLaw(mat.law, 0.005, 20.0), st, strain, local.eps_s)
    assert np.abs(upd.stress - local.stress).max() < 1e-12 * mat.E
    for k in ("eps_s", "eps_v", "rate", "mu_bar", "beta"):
        assert np.abs(getattr(upd, k) - getattr(local, k)).max() < 1e-11
    assert np.array_equal(upd.regime, local.regime)


@pytest.mark.parametrize("name", MATERIALS)
def test_long_wave_tangent_is_the_local_laws_where_the_field_equals_the_local_strain(name):
    """With ε̄ = εs the field's long-wave elimination (`coupling.long_wave_tangent`) gives the
    local law's consistent tangent, while the tangent at fixed ε̄ carries the extra hardening
    g: the first locates the local bifurcation, the second the short-wave stability (measured:
    2.5e-12 E against a gap of 0.26–0.40 E; asserted at 1e-9 and 1e-3)."""
    mat = MATERIALS[name]
    st, strain = random_states(mat, 2000, 4, np.random.default_rng(7))
    local = return_map(mat.law, st, strain, 0.05)
    upd = evaluate(GradientLaw(mat.law, 0.005, 20.0), st, strain, local.eps_s)
    cone = (upd.regime == CONE) & (local.regime == CONE)
    assert cone.sum() > 300
    long_wave = long_wave_tangent(upd.tangent, upd.coupling)
    err = np.abs(long_wave - local.tangent)[cone].max() / mat.E
    gap = np.abs(upd.tangent - local.tangent)[cone].max() / mat.E
    assert err < 1e-9 and gap > 1e-3, (err, gap)
    elastic = upd.regime != CONE
    assert np.array_equal(long_wave[elastic], upd.tangent[elastic])


def test_gradient_friction_raises_the_yield_stress_by_g_times_the_excess():
    """A point above its neighbourhood's average (εs,n − ε̄ = δ) yields as the local cone with
    μ̄l raised by g δ: same return, compared with a Material whose μ̄ is shifted."""
    mat = MATERIALS["rate-independent"]
    st, strain = random_states(mat, 500, 4, np.random.default_rng(9))
    g, delta = 6.0, 0.01
    upd = evaluate(GradientLaw(mat.law, 0.01, g), st, strain, st.eps_s - delta)
    from dataclasses import replace
    shifted = replace(mat, mu_l=mat.mu_l + g * delta, mu_u=mat.mu_u + g * delta)
    ref = return_map(shifted.law, st, strain, 0.05)
    # the shifted law lacks only the g Δλ part: compare where Δλ = 0 (elastic) and the yield test
    elastic = ref.regime == 0
    assert np.array_equal(upd.regime == 0, elastic)
    assert np.abs(upd.stress[elastic] - ref.stress[elastic]).max() < 1e-12 * mat.E


def test_zone_width_closed_form():
    """γ = 2 gives tan ka = −1, ka = 3π/4: the zone is 1.5 π ℓ; g = −2β' is γ = 2."""
    assert width_from_slope(1.0, 2.0) == pytest.approx(1.5 * math.pi, rel=1e-14)
    assert zone_width(0.002, 10.0, -5.0) == pytest.approx(0.003 * math.pi, rel=1e-14)
    # a stiffer gradient (γ -> 1) widens the zone without bound, like 2πℓ/√(γ − 1)
    assert width_from_slope(1.0, 1.0 + 1e-6) == pytest.approx(2 * math.pi * 1e3, rel=1e-3)


@pytest.mark.parametrize("kw, message", [
    ({"length": 0.0}, "length = 0.0 is not allowed"),
    ({"length": -1e-3}, "length = -0.001 is not allowed"),
    ({"length": float("nan")}, "length = nan is not allowed"),
    ({"length": float("inf")}, "length = inf is not allowed"),
    ({"g": 0.0}, "g = 0.0 is not allowed"),
    ({"g": float("nan")}, "g = nan is not allowed"),
])
def test_bad_parameters_are_named(kw, message):
    args = {"length": 1e-3, "g": 8.0, **kw}
    with pytest.raises(ParameterError, match=message):
        GradientLaw(MATERIALS["table"].law, **args)


def test_the_base_is_a_cone_or_a_material():
    """A Material stands for its law (as in PlasticityProblem); another law is refused by name."""
    mat = MATERIALS["table"]
    assert GradientLaw(mat, 1e-3, 8.0).base is mat.law
    with pytest.raises(ParameterError, match="^base = MisesLaw.* expected a GranularLaw"):
        GradientLaw(MisesLaw(E=1e6, nu=0.3, sigma_y=1e3), 1e-3, 8.0)


def test_zone_width_refuses_hardening_and_a_weak_gradient():
    with pytest.raises(ParameterError, match="softening = 1"):
        zone_width(1e-3, 8.0, 1.0)
    with pytest.raises(ParameterError, match="g = 4"):
        zone_width(1e-3, 4.0, -5.0)


def test_friction_exhausted_by_the_field_returns_to_the_apex_without_failing():
    """ε̄ far above εs,n (a global Newton iterate, not a solution): g(εs,n − ε̄) below −μ leaves
    no root of r(Δλ) on the cone (r at q = 0 is μ p > 0); such points go to the apex (σ = 0,
    no coupling) instead of failing the local Newton (which made the global residual NaN and
    cut the step back: 7 of 7 cut-backs of the ℓ = 1.2 mm scene at h = 4 mm, 2026-12-18).
    The other points are the same as without them.  (A tensile trial point with μ < 0 sits
    inside the inverted cone: elastic, also an iterate's artefact.)"""
    mat = MATERIALS["rate-dependent"]
    st, strain = random_states(mat, 400, 4, np.random.default_rng(3))
    law = GradientLaw(mat.law, 0.01, 8.0)
    ebar = st.eps_s.copy()
    ebar[::4] += 1.0                               # μ + g(εs,n − ε̄) ≈ 1.2 − 8: exhausted
    upd, ref = evaluate(law, st, strain, ebar), evaluate(law, st, strain, st.eps_s)
    assert upd.failed == 0
    cone = ref.regime[::4] == CONE                 # compressive, plastic with the field at εs,n
    assert cone.sum() >= 20
    assert np.all(upd.regime[::4][cone] == APEX)
    assert np.abs(upd.stress[::4][cone]).max() == 0.0
    assert np.abs(upd.coupling["d_stress_d_nonlocal"][::4]).max() == 0.0
    rest = np.ones(400, bool)
    rest[::4] = False
    assert np.array_equal(upd.stress[rest], ref.stress[rest])
