"""The initial guess follows the boundary data, not dt: relaxation steps stay put, new kinds of
loading take a tangent solve, bad dt and unconstrained bodies are refused by name, and a long
loop does not grow the memory."""
import numpy as np
import pytest
from petsc4py import PETSc

import dolfinx.fem

from fenics_granular.errors import ParameterError

from compression import build, run, sand

pytestmark = pytest.mark.dolfinx


@pytest.fixture
def loaded():
    sample, problem, platens = build(sand(), h=20e-3, weak=0.8)
    run(sample, problem, platens, 0.012, 6)            # into the plastic range (rate-dependent)
    return sample, problem, platens


def test_relaxation_step_keeps_the_displacement(loaded):
    """Boundary data unchanged, dt > 0: the rate-dependent stress relaxes, u barely moves, and
    Newton starts from the committed state (the dt-scaled extrapolation would have added a
    whole increment and had to take it back)."""
    sample, problem, platens = loaded
    before, rate_before = problem.reaction(platens.top_facets, 1), problem.committed.rate.mean()
    du_last = np.abs(problem.last_increment).max()
    u0 = problem.committed_displacement
    res = problem.solve(1.0 / 6)
    assert res.converged and res.predictor == "relax" and res.iterations <= 3
    assert np.abs(problem.u.x.array - u0).max() <= 0.05 * du_last
    problem.commit()
    after = problem.reaction(platens.top_facets, 1)
    assert 0.0 < after / before < 1.0            # compression relaxes: |σa| decreases
    assert 0.0 < problem.committed.rate.mean() < 0.5 * rate_before      # the flow slows down


def test_predictor_kinds(loaded):
    sample, problem, platens = loaded
    top = float(platens.top.value)
    platens.top.value = top * 1.1                           # same kind of loading, larger step
    res = problem.solve(0.05)
    assert res.converged and res.predictor == "extrapolate"
    problem.reject()
    res = problem.solve(0.05, predictor="tangent")
    assert res.converged and res.predictor == "tangent"
    problem.reject()
    res = problem.solve(0.05, predictor=False)
    assert res.converged and res.predictor == "none"
    problem.reject()


@pytest.mark.parametrize("s", [0.37, 1.8])
def test_extrapolation_is_scaled_by_the_data_ratio(loaded, s):
    """After equal steps Δ, a step of s·Δ is predicted as u_n + s·Δu_last: the ratio is s
    (the data's own), and that start leaves a residual far below that of the committed
    state, a whole step short (measured 1.0e-3 and 1.2e-3 of it; asserted 1e-2)."""
    sample, problem, platens = loaded
    top = float(platens.top.value)
    platens.top.value = top + s * top / 6                    # the 6 steps were equal
    assert problem.loads.ratio() == pytest.approx(s, rel=1e-9)
    start = {}
    for predictor in ("auto", False):
        res = problem.solve(1.0 / 6, predictor=predictor)
        assert res.converged
        start[res.predictor] = res.residual_norms[0]
        problem.reject()
    assert start["extrapolate"] < 1e-2 * start["none"], start


def test_first_step_uses_the_tangent():
    sample, problem, platens = build(sand(), h=40e-3)
    platens.top.value = -1e-4
    res = problem.solve(0.1)
    assert res.converged and res.predictor == "tangent"


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan"), float("inf")])
def test_bad_dt_is_named_and_changes_nothing(loaded, dt):
    sample, problem, platens = loaded
    u0, s0 = problem.committed_displacement, problem.state.stress.copy()
    with pytest.raises(ParameterError, match=r"^dt = .* is not allowed; expected a finite number > 0"):
        problem.solve(dt)
    assert np.array_equal(problem.committed_displacement, u0)
    assert np.array_equal(problem.state.stress, s0)


def test_unconstrained_body_is_refused():
    """Without the corner pin, smooth platens leave the sample free to slide sideways."""
    from fenics_granular.fem import PlasticityProblem, displacement_space, lateral_pressure, platen_bcs
    from fenics_granular.fem.mesh import rectangle_sample

    sample = rectangle_sample(0.08, 0.14, h=40e-3, algorithm="delaunay")
    V = displacement_space(sample.mesh)
    platens = platen_bcs(V, sample)
    _, tractions = lateral_pressure(sample, 105e3)
    with pytest.raises(ParameterError, match=r"^bcs = 2 Dirichlet condition\(s\) is not allowed: they leave a "
                                             r"rigid-body motion free \(.*translation in x"):
        PlasticityProblem(V, sand(), platens.bcs[:2], tractions, initial_stress=[-105e3, -210e3, -105e3, 0])


def _resident_mb():
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmRSS")) / 1024.0


def test_a_long_load_loop_keeps_its_memory():
    """300 solves (committed and rejected, loaded and relaxing) on 2 000 dofs hold the resident
    memory: petsc4py here never frees a Vec dropped without destroy(), and the predictor's data
    once took up to eight new Vecs a solve (+20 MB over these solves; the 8 mm scene grew by
    0.16 MB a step)."""
    sample, problem, platens = build(sand(), h=10e-3)
    run(sample, problem, platens, 0.004, 4)
    top = float(platens.top.value)

    def cycle(k):
        platens.top.value = top * (1.0 + 1e-3 * (k % 3))      # loaded twice, then a relaxation
        res = problem.solve(0.01)
        assert res.converged
        problem.commit() if k % 2 == 0 else problem.reject()

    for k in range(30):                                   # allocator and caches settle
        cycle(k)
    before = _resident_mb()
    for k in range(300):
        cycle(k)
    assert _resident_mb() - before < 3.0, (before, _resident_mb())


@pytest.mark.parametrize("where", ["dirichlet", "traction"])
def test_non_finite_boundary_data_is_named_and_changes_nothing(where):
    """A NaN in a Dirichlet value or a load would make every step size fail as
    DIVERGED_FNORM_NAN and be cut back as if Newton had failed; it is refused by name before
    the step starts, and the next step with finite data goes on from the committed state."""
    import ufl

    from fenics_granular.fem import PlasticityProblem, displacement_space, platen_bcs
    from fenics_granular.fem.mesh import rectangle_sample

    sample = rectangle_sample(0.08, 0.14, h=40e-3, algorithm="delaunay")
    V = displacement_space(sample.mesh)
    platens = platen_bcs(V, sample)
    pressure = dolfinx.fem.Constant(sample.mesh, PETSc.ScalarType(-105e3))
    n = ufl.FacetNormal(sample.mesh)
    ds = ufl.Measure("ds", domain=sample.mesh, subdomain_data=sample.facet_tags)
    problem = PlasticityProblem(V, sand(), platens.bcs, [(pressure * n, ds)],
                                initial_stress=[-105e3, -105e3, -105e3, 0.0])
    platens.top.value = -1e-4
    assert problem.solve(0.1).converged
    problem.commit()
    u0, s0 = problem.committed_displacement, problem.state.stress.copy()
    if where == "dirichlet":
        platens.top.value, match = float("nan"), r"^norm of the Dirichlet values = nan is not allowed"
    else:
        pressure.value, match = float("inf"), r"^norm of the loads \(tractions, body force\) = (nan|inf) is not"
    with pytest.raises(ParameterError, match=match):
        problem.solve(0.1)
    assert np.array_equal(problem.committed_displacement, u0)
    assert np.array_equal(problem.state.stress, s0)
    platens.top.value, pressure.value = -2e-4, -105e3
    assert problem.solve(0.1).converged


def test_dirichlet_data_set_before_the_problem_are_not_extrapolated_again():
    """Both platens lifted 1 mm before the problem is made (u = 0 there): the first step carries
    the sample up and loads it, so the second one's data change is of a new kind (a tangent
    solve) and the later ones extrapolate only the loading.  (Taking the data present at
    construction as committed, the second step repeated the 1 mm lift and diverged.)  Every
    step is the unlifted sample's plus the rigid lift, in as many Newton iterations (±1)."""
    lift = 1e-3
    runs = []
    for offset in (0.0, lift):
        sample, problem, platens = build(sand(), weak=0.8, offset=offset)
        history = run(sample, problem, platens, 0.012, 6, offset=offset)
        runs.append((problem, [(r.iterations, r.predictor) for r in history]))
    (ref, ref_steps), (lifted, steps) = runs
    assert [p for _, p in steps] == ["tangent", "tangent"] + ["extrapolate"] * 4
    assert [p for _, p in ref_steps] == ["tangent"] + ["extrapolate"] * 5
    assert all(abs(a[0] - b[0]) <= 1 for a, b in zip(steps, ref_steps))
    du = (lifted.u.x.array - ref.u.x.array).reshape(-1, 2)
    scale = np.abs(ref.u.x.array).max()
    assert np.abs(du[:, 0]).max() <= 1e-9 * scale and np.abs(du[:, 1] - lift).max() <= 1e-9 * scale
    stress = np.abs(ref.committed.stress).max()
    assert np.abs(lifted.committed.stress - ref.committed.stress).max() <= 1e-8 * stress
