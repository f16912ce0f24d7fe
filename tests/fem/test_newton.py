"""Newton: quadratic convergence at rtol 1e-10 and few iterations, a Taylor test of the
assembled Jacobian in a plastic state, GMRES + GAMG agreeing with LU, failure plumbing."""
import numpy as np
import pytest

from fenics_granular.fem import compat

from compression import build, run, sand

pytestmark = pytest.mark.dolfinx
FLOOR = 1e-11          # relative round-off floor of the residual (local return map tol 1e-12)


@pytest.fixture(scope="module")
def loaded():
    """Rate-dependent sand with a weak disc, 15 steps to 2.4 % axial strain (before the peak,
    where the band forms and plain Newton needs cut-backs), h = 10 mm."""
    sample, problem, platens = build(sand(), h=10e-3, weak=0.8)
    history = run(sample, problem, platens, 0.024, 15)
    return sample, problem, platens, history


def test_quadratic_convergence(loaded):
    *_, history = loaded
    orders, ratios = [], []
    for res in history:
        assert res.residual_norms[-1] <= 1e-10 * max(res.residual_norms[0], res.force_scale)
        e = np.array(res.residual_norms) / max(res.residual_norms[0], res.force_scale)
        for k in range(1, len(e) - 1):
            if e[k + 1] > FLOOR:
                orders.append(np.log(e[k + 1] / e[k]) / np.log(e[k] / e[k - 1]))
                ratios.append(np.log(e[k + 1]) / np.log(e[k]))
    assert len(orders) >= 10
    # order estimate ln(e_k+1/e_k)/ln(e_k/e_k-1) and the tail ratio ln e_k+1/ln e_k
    assert 1.8 <= np.median(orders) <= 2.3, orders
    assert min(orders) >= 1.4, orders
    assert 1.6 <= np.median(ratios) <= 2.3, ratios
    assert np.mean([r.iterations for r in history]) <= 6
    assert all(r.return_map_failures == 0 for r in history)


def test_taylor_jacobian(loaded):
    """‖r(x + h d) − r(x)‖ = O(h) and ‖r(x + h d) − r(x) − h J d‖ = O(h²) mid-step."""
    sample, problem, platens, _ = loaded
    platens.top.value = -0.0256 * sample.height
    problem.dt = 1.0 / 15
    x = compat.petsc_vec(problem.u).copy()
    with x.localForm() as loc:
        loc.array[:] = problem.committed_displacement + 0.5 * problem.last_increment
    compat.set_bc(x, problem.bcs)                    # on the constraint: the lifting vanishes
    x.ghostUpdate()
    r0 = problem.residual_vector(x)
    regime = problem.trial_response.regime.copy()
    assert np.mean(regime == 1) > 0.5 and not (regime == 2).any()   # plastic, no apex
    J = problem.jacobian_matrix(x)
    rng = np.random.default_rng(0)
    d = x.duplicate()
    d.setArray(rng.uniform(-1, 1, d.getLocalSize()) * 1e-7)  # [m]: strains ~1 % of the step
    compat.set_bc(d, problem.bcs, None, 0.0)         # directions tangent to the constraint
    Jd = d.duplicate()
    J.mult(d, Jd)
    first, second = [], []
    for h in 2.0 ** -np.arange(0, 6):
        xh = x.copy()
        xh.axpy(h, d)
        xh.ghostUpdate()
        diff = problem.residual_vector(xh)
        assert np.array_equal(problem.trial_response.regime, regime)   # smooth over the whole range
        diff.axpy(-1.0, r0)
        first.append(diff.norm())
        diff.axpy(-h, Jd)
        second.append(diff.norm())
    first, second = np.array(first), np.array(second)
    rate1 = np.log2(first[:-1] / first[1:])
    rate2 = np.log2(second[:-1] / second[1:])
    assert np.allclose(rate1, 1.0, atol=0.1), rate1
    assert np.allclose(rate2, 2.0, atol=0.2), rate2
    assert second[0] < 0.1 * first[0]
    problem.reject()


def test_gamg_equals_lu(loaded):
    """GMRES + GAMG (rigid-body near-nullspace) converges on the plastic tangent and gives
    LU's answer."""
    sample, problem, platens, _ = loaded
    opts = {"ksp_type": "gmres", "pc_type": "gamg", "ksp_rtol": 1e-12, "ksp_max_it": 500}
    sample2, other, platens2 = build(sand(), h=10e-3, weak=0.8, petsc_options=opts)
    assert other.snes.getKSP().getPC().getType() == "gamg"
    history = run(sample2, other, platens2, 0.024, 15)
    assert all(r.linear_iterations > 2 * r.iterations for r in history if r.iterations)  # iterative
    ref = problem.reaction(platens.top_facets, 1)
    got = other.reaction(platens2.top_facets, 1)
    assert abs(got - ref) <= 1e-8 * abs(ref)
    scale = np.abs(problem.state.stress).max()
    assert np.abs(other.state.stress - problem.state.stress).max() <= 1e-8 * scale


def test_failed_return_map_stops_newton(monkeypatch):
    """A local failure makes the residual NaN: SNES stops, the step is not converged, and
    reject() restores the committed displacement."""
    sample, problem, platens = build(sand(), h=20e-3)
    run(sample, problem, platens, 0.002, 1)
    before = problem.u.x.array.copy()
    real = problem.points.evaluate

    def failing(*args, **kw):
        trial = real(*args, **kw)
        trial.failed = 1          # as if one point's local Newton had not converged
        return trial

    monkeypatch.setattr(problem.points, "evaluate", failing)
    platens.top.value = -0.004 * sample.height
    res = problem.solve(0.1)
    assert not res.converged and res.return_map_failures == 1
    assert res.reason_name == "DIVERGED_FNORM_NAN"
    with pytest.raises(ValueError):
        problem.commit()
    problem.reject()
    assert np.array_equal(problem.u.x.array, before)


def test_checkpoint_restart_continues_exactly():
    """A run restored from a checkpoint gives the uninterrupted run's next steps."""
    a = build(sand(), h=20e-3, weak=0.8)
    run(*a, 0.01, 5)
    saved = a[1].checkpoint()
    ref = []
    for k in (6, 7):
        a[2].top.value = -0.002 * k * a[0].height
        assert a[1].solve(0.2).converged
        a[1].commit()
        ref.append(a[1].reaction(a[2].top_facets, 1))
    b = build(sand(), h=20e-3, weak=0.8)
    b[1].restore(saved)
    for k, want in zip((6, 7), ref):
        b[2].top.value = -0.002 * k * b[0].height
        res = b[1].solve(0.2)
        assert res.converged
        b[1].commit()
        assert abs(b[1].reaction(b[2].top_facets, 1) - want) <= 1e-10 * abs(want)
    scale = np.abs(a[1].state.stress).max()
    assert np.abs(b[1].state.stress - a[1].state.stress).max() <= 1e-8 * scale
