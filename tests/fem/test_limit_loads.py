"""Collapse loads through the plugin API alone (own gmsh mesh, own boundary conditions, own
load loop): the thick cylinder's p_a/p_b = (b/a)^((Kp − 1)/Kp) and Rankine's active thrust,
within 0.5 % of the closed form, <= 6 Newton iterations per step and no failed step, for stiff
and soft materials and for a load loop that changes its increment at fixed dt (coarse meshes' plateaus: within 0.5 % of
the closed form, measured 0.18–0.19 %); Prandtl's punch
(von Mises) converging on (2 + π) σy/√3 from above as the footing's edge is refined."""
import numpy as np
import pytest

from fenics_granular.errors import ParameterError
from fenics_granular.studies import limit_loads as ll
from fenics_granular.studies.limit_load_bench import GRADIENT_MODULUS, regularised

pytestmark = pytest.mark.dolfinx
COARSE = {"cavity": dict(h=10e-3), "active_wall": dict(h=0.25)}


def _run(problem, **kw):
    fn = ll.cavity if problem == "cavity" else ll.active_wall
    out = fn(steps=20, **COARSE[problem], **kw)
    return out, [load for _, load in out.pop("history")]


@pytest.mark.parametrize("E_over_p", [1e3, 1e4, 1e5])
@pytest.mark.parametrize("problem", ["cavity", "active_wall"])
def test_collapse_plateau_matches_the_closed_form(problem, E_over_p):
    out, load = _run(problem, E_over_p=E_over_p)
    assert abs(out["error"]) <= 0.005, out        # measured 0.18 % (cavity), 0.19 % (wall)
    assert out["last_change"] <= 1e-3, out                  # on the plateau, not on the way up
    assert out["failed_steps"] == 0 and out["mean_iterations"] <= 6, out
    # it starts well away from the collapse load: the plateau is reached, not assumed
    assert abs(load[0] / out["closed_form"] - 1.0) > 0.3


@pytest.mark.parametrize("problem", ["cavity", "active_wall"])
def test_varying_increments_at_fixed_dt_cost_what_equal_ones_cost(problem):
    """The predictor follows the boundary data: halving and doubling the increment at dt = 1
    needs no more Newton iterations (within 10 %) than equal increments."""
    equal, _ = _run(problem, kind="proportional")
    varying, _ = _run(problem, kind="varying")
    assert varying["failed_steps"] == 0
    assert varying["mean_iterations"] <= 1.1 * equal["mean_iterations"], (equal, varying)
    assert abs(varying["plateau"] / equal["plateau"] - 1.0) < 1e-3


def test_near_associative_cone_reaches_its_own_closed_form():
    """μ = 1, β = 0.8: a different Kp (sin φ from `plane_strain_sin_phi`), within 0.5 %
    (measured 0.18 %); the closed forms differ by 0.43 %, and so must the FE plateaus."""
    out, _ = _run("cavity", beta=0.8)
    base, _ = _run("cavity", beta=0.5)
    assert abs(out["error"]) <= 0.005 and out["failed_steps"] == 0
    assert out["closed_form"] > base["closed_form"] * 1.002
    assert out["plateau"] > base["plateau"] * 1.002                    # measured: 1.0043


@pytest.fixture(scope="module")
def punches():
    """The punch on two edge refinements, with a backtracking line search: without it the
    footing edge's first yield costs 1–2 halved steps (the full Newton step overshoots where
    the trial stress is far past yield and the perfectly plastic tangent is soft)."""
    return {h: ll.punch(h_edge=h, steps=20, petsc_options=ll.BT) for h in (0.05, 0.02)}


def test_punch_converges_on_prandtl_from_above(punches):
    coarse, fine = punches[0.05], punches[0.02]
    for out in (coarse, fine):
        assert 0.0 < out["error"] <= 0.03, out                  # a displacement method: above the limit
        assert out["last_change"] <= 1e-3 and out["history"][1][1] < 0.7, out
        assert out["failed_steps"] == 0 and out["mean_iterations"] <= 6, out
    assert fine["error"] <= 0.5 * coarse["error"], (coarse["error"], fine["error"])


def test_punch_depends_on_e_only_through_the_settlement(punches):
    """Weightless, stress-free start, no hardening: pressures at the same settlement/(σy/E) are
    the same for E/σy = 10³ and 10⁵ — no absolute tolerance or stiffness hides in the solver."""
    stiff = ll.punch(h_edge=0.05, steps=20, petsc_options=ll.BT, E_over_p=1e5)
    soft = punches[0.05]
    a, b = np.array(soft["history"]), np.array(stiff["history"])
    assert np.allclose(a[:, 0], 100.0 * b[:, 0], rtol=1e-12)
    assert np.abs(a[:, 1] - b[:, 1]).max() <= 1e-8


def test_the_non_associative_plateau_has_lost_ellipticity(punches):
    """At collapse a perfectly plastic cone with β < μ is past Rudnicki–Rice's bifurcation
    (h = 0 < h_crit): det A(n) of the consistent tangent is negative for some band normal at
    the yielding points, by an amount that scales as (μ − β)² (the leading term of h_crit);
    associative perfect plasticity (the von Mises punch) sits on the boundary, det = 0.  The
    closed forms hold either way.  The bench's failed steps on fine meshes come with this
    (docs/limit_loads.md)."""
    det = {beta: _run("cavity", beta=beta)[0]["det_min"] for beta in (0.5, 0.8, 0.95)}
    assert all(d < 0.0 for d in det.values()), det
    for beta in (0.8, 0.95):
        expected = ((1.0 - beta) / 0.5) ** 2                   # (μ − β)² against β = 0.5
        assert det[beta] / det[0.5] == pytest.approx(expected, rel=0.25), det
    assert abs(punches[0.05]["det_min"]) <= 1e-10, punches[0.05]["det_min"]


@pytest.mark.parametrize("E_over_p", [1e3, 1e5])
def test_near_associative_cylinder_collapses_on_a_fine_mesh_without_a_failed_step(E_over_p):
    """The 2.5 mm cylinder under increments that halve and double at fixed dt: with β = 0.5 it
    fails 90 steps on its plateau (loss of ellipticity, bench), with β = 0.95 (det A ≈ −7·10⁻⁵
    at collapse) none, in about two Newton iterations a step, and its plateau is 0.01 % from
    the closed form (bench limit-loads --beta 0.95)."""
    out = ll.cavity(h=2.5e-3, beta=0.95, E_over_p=E_over_p, kind="varying", steps=30)
    assert out["failed_steps"] == 0 and out["max_iterations"] <= 6, out
    assert abs(out["error"]) <= 1e-3 and out["last_change"] <= 1e-3, out



FINE = ((ll.cavity, 2.5e-3), (ll.active_wall, 0.0625))


# Backward Euler's reference meshes: the cylinder's fine one; the wall's 250 mm one, where the
# local law fails no step.  On its fine mesh the local wall is past loss of ellipticity and
# round-off picks the path: +0.17 % on Debian 12, a band and +4.2 % on Debian 13 (2026-12-25).
REFERENCE = ((ll.cavity, 2.5e-3), (ll.active_wall, 0.25))


@pytest.fixture(scope="module")
def implicit_plateaus():
    """Backward Euler under equal increments (`REFERENCE` meshes); the plateau does not depend
    on E/|p| (statically determinate), nor, where the path is well-posed, on the mesh (the
    wall's 0.17 % above Rankine is the load loop's approach: `coarse_wall`)."""
    return [fn(h=h, E_over_p=1e3, kind="proportional")["plateau"] for fn, h in REFERENCE]


@pytest.mark.parametrize("E_over_p", [1e3, 1e5])
def test_implex_reaches_the_non_associative_plateaus_of_the_fine_meshes(E_over_p, implicit_plateaus):
    """μ = 1, β = 0.5 on the fine meshes where backward Euler's Newton cannot settle (README
    "Limit loads": the 2.5 mm cylinder under varying increments fails 90 steps, the 62.5 mm wall
    36 and its plateau moves by 2.5 %): integrated by IMPL-EX (`material.Implex`, Δλ
    extrapolated by the problem's data ratio) no step fails, at most 3 Newton iterations a step,
    and each plateau is backward Euler's under equal increments to 1e-3 (on `REFERENCE`'s
    meshes), as varying and equal increments agree on the coarse meshes."""
    for (fn, h), plateau in zip(FINE, implicit_plateaus):
        implex = fn(h=h, E_over_p=E_over_p, kind="varying", scheme="implex")
        assert implex["failed_steps"] == 0 and implex["max_iterations"] <= 3, implex
        assert abs(implex["plateau"] / plateau - 1.0) <= 1e-3, (implex, plateau)
        assert abs(implex["error"]) <= 0.03 and implex["last_change"] <= 1e-3, implex


def test_a_bad_scheme_is_named():
    with pytest.raises(ParameterError, match="scheme = 'explicit'"):
        ll.cavity(h=10e-3, scheme="explicit")


@pytest.fixture(scope="module")
def coarse_wall():
    """The local wall on the 250 mm mesh (no failed step there): its plateau, 0.17 % above
    Rankine's, is the load loop's approach to the plateau, not the mesh's (the same on the
    62.5 mm mesh, bench)."""
    return ll.active_wall(h=0.25)


def test_the_regularised_wall_keeps_short_waves_elliptic_and_collapses_at_rankine(coarse_wall):
    """The gradient law of `bench limit-loads` (ℓ = h, g = GRADIENT_MODULUS) on the 125 mm mesh,
    where the local law fails 34 steps (2026-12-25): no failed step, at most 3 Newton
    iterations, the tangent at fixed ε̄ elliptic at collapse (the field regularises), and the
    plateau the local law's: the collapse is homogeneous, ε̄ = εs, so the field adds no
    strength (measured 4e-5 apart; the local plateau itself is Rankine's to 0.5 %)."""
    out = ll.active_wall(h=0.125, law_of=regularised(0.125))
    assert out["failed_steps"] == 0 and out["max_iterations"] <= 3, out
    assert out["det_min"] > 0.0, out
    assert abs(out["error"]) <= 0.005 and out["last_change"] <= 1e-3, out
    assert out["plateau"] == pytest.approx(coarse_wall["plateau"], rel=5e-4)


@pytest.mark.parametrize("E_over_p", [1e3, 1e4])
def test_the_short_wave_deficit_of_the_wall_scales_with_the_stiffness(E_over_p, coarse_wall):
    """det A of the tangent at fixed ε̄ at collapse turns positive between g = 0.5 and 1 ×
    GRADIENT_MODULUS E/|p|/10⁴ (measured crossing 333 at 10⁴ and 33 at 10³, 30 steps): at fixed
    ε̄ the field is a hardening g|p|/3 that must exceed Rudnicki–Rice's h_crit = 0.0112 G at the
    shallowest point (docs/internal_length.md), so g ∝ E/|p|; with half the modulus
    the field leaves the short waves unstable (the old g = 8 failed 46 steps of the 62.5 mm
    wall).  Either way the homogeneous collapse keeps Rankine's plateau."""
    g = GRADIENT_MODULUS * E_over_p / 1e4
    dets = {}
    for factor in (0.5, 1.0):
        out = ll.active_wall(h=0.25, E_over_p=E_over_p, law_of=regularised(0.25, factor * g))
        assert out["plateau"] == pytest.approx(coarse_wall["plateau"], rel=5e-4)
        dets[factor] = out["det_min"]
    assert dets[0.5] < 0.0 < dets[1.0], dets
