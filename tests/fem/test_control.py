"""Indirect (lateral-expansion) control: the bordered Newton solve of `fem.control`.

On a loaded, plastic sample, prescribing the lateral expansion that a displacement-controlled
step produced must give back that step's platen displacement and field, with Newton's
quadratic convergence (the augmented system is solved exactly)."""
import numpy as np
import pytest
import ufl
from petsc4py import PETSc

import dolfinx.fem

from fenics_granular.errors import ParameterError
from fenics_granular.fem import LEFT, RIGHT
from fenics_granular.fem.control import IndirectControl

from compression import build, run, sand
from gradient_parallel import gradient


def _widening(sample, problem):
    v = ufl.TestFunction(problem.V)
    ds = ufl.Measure("ds", domain=sample.mesh, subdomain_data=sample.facet_tags)
    return v[0] / sample.height * ds(RIGHT) - v[0] / sample.height * ds(LEFT)


@pytest.mark.filterwarnings("ignore::fenics_granular.errors.ResolutionWarning")
@pytest.mark.parametrize("model,offset,law_of", [("rate-dependent", 0.0, None),
                                                 ("no-dilatancy", 0.0, None),
                                                 ("rate-dependent", 1e-3, None),
                                                 ("rate-dependent", 0.0, gradient),
                                                 ("rate-independent", 1e-3, gradient)])
def test_prescribed_expansion_recovers_the_displacement_controlled_step(model, offset, law_of):
    """offset: the sample lifted 1 mm, its bottom held there — a second non-zero Dirichlet
    value, which ∂r/∂λ must leave out (it did not: the tail went linear, 7e-8 after 3 iterations
    where the unlifted sample reaches 2e-10).  law_of = gradient: the nonlocal law, whose
    unknowns are [u, ε̄]; ∂r/∂λ then has field rows too (the coupling to u's Dirichlet dofs:
    without them the tail goes linear)."""
    sample, problem, platens = build(sand(model), h=20e-3, weak=0.9, offset=offset, law_of=law_of)
    control = IndirectControl(problem, platens.top, _widening(sample, problem))
    n, strain = 20, 0.03
    run(sample, problem, platens, strain, n, on_step=lambda k, res: control.commit(), offset=offset)
    assert problem.committed.regime.max() >= 1                 # plastic points take part
    # the next step under displacement control: its expansion and platen value
    lam_ref = offset - strain * (n + 1) / n * sample.height
    platens.top.value = lam_ref
    ref = problem.solve(1.0 / n)
    assert ref.converged
    c_ref, u_ref = control.value(), problem.u.x.array.copy()
    field_ref = None if problem.field is None else problem.field.function.x.array.copy()
    problem.reject()
    control.reject()
    # the same step under lateral control, λ starting from the extrapolated platen value
    control.target = c_ref
    control.predict(1.0 / n)
    res = problem.solve(1.0 / n, control=control)
    assert res.converged, res.reason_name
    assert float(platens.top.value) == pytest.approx(lam_ref, rel=1e-8)
    assert np.abs(problem.u.x.array - u_ref).max() <= 1e-8 * np.abs(u_ref).max()
    assert control.value() == pytest.approx(c_ref, rel=1e-12)
    if field_ref is not None:
        field = problem.field.function.x.array
        assert np.abs(field - field_ref).max() <= 1e-8 * np.abs(field_ref).max()
    e = np.array(res.residual_norms) / res.residual_norms[0]
    # quadratic: e_k+1 <= C e_k² with a modest C above the round-off floor (a wrong ∂r/∂λ would
    # leave a linear rate), and no more iterations than the displacement-controlled step + 1
    pairs = [(e[k], e[k + 1]) for k in range(1, len(e) - 1) if e[k + 1] > 1e-9]
    assert pairs and all(b <= 100.0 * a * a for a, b in pairs), e
    assert len(e) <= len(ref.residual_norms) + 1


@pytest.mark.parametrize("divtol", [None, -1.0])
def test_a_diverging_bordered_iteration_stops_like_snes(divtol):
    """A lateral target out of reach (the width shrinking by half in one step, at εa = 3 %):
    the bordered Newton iteration diverges.  With SNES's default divergence test it stops at
    the first residual above 10⁴ × ‖r0‖ (DIVERGED_DTOL), as an axial SNES step would;
    `snes_divergence_tolerance = -1` lets it run on to the iteration limit, as for SNES."""
    opts = None if divtol is None else {"snes_divergence_tolerance": divtol}
    sample, problem, platens = build(sand("rate-dependent"), h=20e-3, weak=0.9, petsc_options=opts)
    control = IndirectControl(problem, platens.top, _widening(sample, problem))
    run(sample, problem, platens, 0.03, 10, on_step=lambda k, res: control.commit())
    lam, u = float(platens.top.value), problem.committed_displacement
    control.target = control.value() - 0.5 * sample.width
    control.predict(0.0)
    res = problem.solve(0.1, control=control)
    problem.reject()
    control.reject()
    norms = np.array(res.residual_norms)
    assert not res.converged
    if divtol is None:
        assert res.reason_name == "DIVERGED_DTOL"
        assert norms[-1] > 1e4 * norms[0] and np.all(norms[1:-1] <= 1e4 * norms[0])
    else:
        assert res.reason_name == "DIVERGED_MAX_IT" and len(norms) == control.max_it + 1
        assert norms.max() > 1e4 * norms[0]
    # the committed state is untouched by the failed try
    assert float(platens.top.value) == lam
    assert np.array_equal(problem.u.x.array, u)


@pytest.mark.parametrize("target", [None, float("nan")])
def test_a_missing_or_non_finite_target_is_named(target):
    sample, problem, platens = build(sand("rate-dependent"), h=40e-3)
    control = IndirectControl(problem, platens.top, _widening(sample, problem))
    control.target = target
    with pytest.raises(ParameterError, match=r"^IndirectControl.target = (None|nan) is not allowed"):
        problem.solve(0.1, control=control)
    assert np.array_equal(problem.u.x.array, problem.committed_displacement)


def test_a_constant_that_sets_no_dirichlet_value_is_refused():
    """λ must be a prescribed displacement: a Constant that no Dirichlet condition holds (here a
    fresh one, as a load's would be) gives ∂r/∂λ = 0 and a division by zero in the first
    iteration; it is named when the control is made."""
    sample, problem, platens = build(sand("rate-dependent"), h=40e-3)
    stray = dolfinx.fem.Constant(sample.mesh, PETSc.ScalarType(105e3))
    with pytest.raises(ParameterError, match=r"^IndirectControl constant = 'Constant\(105000\)' is not allowed"):
        IndirectControl(problem, stray, _widening(sample, problem))
    assert float(stray.value) == 105e3
    IndirectControl(problem, platens.top, _widening(sample, problem))      # the platen's is accepted


@pytest.mark.filterwarnings("ignore::fenics_granular.errors.ResolutionWarning")
@pytest.mark.parametrize("law_of", [None, gradient])
def test_sensitivity_is_the_slope_of_the_equilibrium_path(law_of):
    """dc/dλ from the tangent (one solve with the Jacobian last factored) against the slope of
    the step's own solutions: the same step from the same committed state and dt, solved at
    λ ± δ, central difference of c (a plastic, loading step: its points stay on their branch).
    Measured 2026-12-18: 1.6e-9 and 9e-10 (local, gradient); asserted 1e-6."""
    sample, problem, platens = build(sand(), h=20e-3, weak=0.9, law_of=law_of)
    control = IndirectControl(problem, platens.top, _widening(sample, problem))
    run(sample, problem, platens, 0.02, 8, on_step=lambda k, res: control.commit())
    lam = float(platens.top.value) - 0.02 / 8 * sample.height       # the next step's platen
    platens.top.value = lam
    assert problem.solve(1.0 / 8).converged
    slope = control.sensitivity()
    problem.reject()
    delta, c = 1e-6 * sample.height, []
    for sign in (1.0, -1.0):
        platens.top.value = lam + sign * delta
        assert problem.solve(1.0 / 8).converged
        c.append(control.value())
        problem.reject()
    fd = (c[0] - c[1]) / (2 * delta)
    print(f"dc/dλ tangent {slope:.10g}, path {fd:.10g}")
    assert slope < 0 and slope == pytest.approx(fd, rel=1e-6)
