"""The internal length in the finite-element problem (fem.nonlocal_field): the block Jacobian
against finite differences, the local law on homogeneous states, restarts by position, one
path on 1 and 2 ranks, and the refusals."""
import warnings

import numpy as np
import pytest

from compression import build, run, sand, shuffled
from fenics_granular.errors import ParameterError, ResolutionWarning
from fenics_granular.fem.restart_rows import row_groups
from fenics_granular.material.gradient import GradientLaw
from gradient_parallel import gradient
from mpi_run import mpirun_json

pytestmark = pytest.mark.dolfinx
# the 20 mm sample meshes for speed: their longest edges exceed ℓ = 20 mm a little
COARSE = pytest.mark.filterwarnings("ignore::fenics_granular.errors.ResolutionWarning")


def fd_blocks(problem, rng, h=1e-7):
    """max |J d − (r(x + hd) − r(x − hd))/2h| / max |J d| over the displacement rows and over
    the field rows, for a random direction d at x = the committed step plus half its last
    increment (u and ε̄): a loading iterate, so that its plastic points stay plastic on the
    stencil (at the committed strain itself every point's trial is exactly elastic)."""
    problem.u.x.array[:] += 0.5 * problem.last_increment
    problem.field.extrapolate(0.5)
    x = problem._b.duplicate()
    problem._pack(x)
    A = problem.jacobian_matrix(x)
    d = x.duplicate()
    d.array[:] = rng.normal(0.0, 1e-4, x.getLocalSize())
    xs = [x.copy() for _ in range(2)]
    xs[0].axpy(h, d)
    xs[1].axpy(-h, d)
    rp, rm = (problem.residual_vector(v).array.copy() for v in xs)
    Jd = x.duplicate()
    A.mult(d, Jd)
    err, n = np.abs((rp - rm) / (2 * h) - Jd.array), problem._n_u
    name = problem.points.zones[0].law.nonlocal_variable       # eps_s or eps_p
    plastic = float(np.mean(problem.trial_response.fields[name] > problem.state.arrays()[name]))
    rows = (slice(0, n), slice(n, None))
    return [float(err[r].max() / np.abs(Jd.array[r]).max()) for r in rows], plastic


@COARSE
def test_block_jacobian_matches_finite_differences():
    """All four blocks at a plastic, non-uniform iterate (weak disc, εa = 2 %, halfway into the
    next step), to 1e-6 (measured 1e-8 to 1e-7 at h = 1e-7, 1e-6 at 1e-9: round-off)."""
    sample, problem, platens = build(sand(), h=20e-3, weak=0.8, law_of=gradient)
    run(sample, problem, platens, 0.02, 8)
    platens.top.value = -0.0225 * sample.height
    problem.dt = 1.0 / 8
    fields = problem.point_fields()
    assert np.ptp(fields["eps_s"] - fields["eps_s_nonlocal"]) > 1e-4     # the coupling acts
    errors, plastic = fd_blocks(problem, np.random.default_rng(0))
    assert plastic > 0.5
    assert max(errors) < 1e-6, errors


@COARSE
def test_homogeneous_compression_is_the_local_law():
    """Without an imperfection the state stays uniform, ε̄ = εs, and the gradient friction never
    acts: reactions and stresses equal the local law's to 1e-10 up to the peak (εa = 3 %)."""
    histories = []
    for law_of in (None, gradient):
        sample, problem, platens = build(sand(), h=20e-3, law_of=law_of)
        reactions = []
        run(sample, problem, platens, 0.03, 12, lambda k, r: reactions.append(
            problem.reaction(platens.top_facets, 1)))
        histories.append((np.array(reactions), problem.point_fields()))
    (r_loc, f_loc), (r_grad, f_grad) = histories
    assert np.abs(r_grad - r_loc).max() < 1e-10 * np.abs(r_loc).max()
    for k in ("q", "p", "eps_s"):
        assert np.abs(f_grad[k] - f_loc[k]).max() < 1e-10 * np.abs(f_loc[k]).max()
    assert np.abs(f_grad["eps_s_nonlocal"] - f_grad["eps_s"]).max() < 1e-10 * f_grad["eps_s"].max()


@COARSE
def test_restore_from_shuffled_rows_continues_exactly():
    """The field's nodes are matched by position like the displacement's (another partition).
    The replayed return map starts its local Newton afresh, so the next step agrees to the
    local tolerance (measured: u to 2e-18 m of 1e-3 m), not bit for bit."""
    a = build(sand(), h=20e-3, weak=0.8, law_of=gradient)
    run(*a, 0.01, 5)
    saved = a[1].checkpoint()
    assert "field_xy" in saved and "field" in row_groups(saved)["field_xy"]
    b = build(sand(), h=20e-3, weak=0.8, law_of=gradient)
    b[1].restore(shuffled(saved))
    assert np.array_equal(b[1].field.function.x.array, a[1].field.function.x.array)
    for p in (a, b):
        p[2].top.value = -0.012 * p[0].height
        assert p[1].solve(0.2).converged
        p[1].commit()
    for fa, fb in ((a[1].u, b[1].u), (a[1].field.function, b[1].field.function)):
        assert np.abs(fb.x.array - fa.x.array).max() < 1e-12 * np.abs(fa.x.array).max()


@COARSE
def test_a_local_checkpoint_is_refused_by_a_gradient_problem():
    a = build(sand(), h=20e-3, weak=0.8)
    run(*a, 0.005, 1)
    b = build(sand(), h=20e-3, weak=0.8, law_of=gradient)
    with pytest.raises(ParameterError, match="nonlocal field"):
        b[1].restore(a[1].checkpoint())


@COARSE
def test_mixed_and_mismatched_laws_are_refused():
    with pytest.raises(ParameterError, match="a local law beside a nonlocal one"):
        build(sand(), h=40e-3, weak=0.8, law_of=lambda m: m if m.mu_l < 1.1 else gradient(m))
    with pytest.raises(ParameterError, match="one internal length"):
        build(sand(), h=40e-3, weak=0.8,
              law_of=lambda m: GradientLaw(m.law, 0.01 if m.mu_l < 1.1 else 0.02, 8.0))


@pytest.mark.mpi
def test_two_ranks_follow_the_one_rank_path(tmp_path):
    """Past the band's onset (εa = 5 %) the regularised problem has one path: the same Newton
    counts and reactions, cell fields to 1e-8 on 1 and 2 ranks."""
    one, two = (mpirun_json(n, "gradient_parallel.py", tmp_path / f"{n}.json", timeout=300)
                for n in (1, 2))
    assert (one["ranks"], two["ranks"]) == (1, 2)
    assert one["iterations"] == two["iterations"]
    r1, r2 = np.array(one["reactions"]), np.array(two["reactions"])
    assert np.abs(r1 - r2).max() <= 1e-8 * np.abs(r1).max()
    c1, c2 = np.array(one["cells"]), np.array(two["cells"])
    assert np.abs(c1[:, :2] - c2[:, :2]).max() <= 1e-12
    for col in range(2, c1.shape[1]):
        assert np.abs(c1[:, col] - c2[:, col]).max() <= 1e-8 * np.abs(c1[:, col]).max()
    assert np.ptp(c1[:, 2]) > 0.5 * c1[:, 2].max()        # a localized, non-trivial state


def test_a_coarse_mesh_is_warned_with_both_sizes():
    """The longest edge of a 40 mm Delaunay mesh (> 40 mm) against 1.5 ℓ = 30 mm; h = 10 mm is
    quiet."""
    with pytest.warns(ResolutionWarning, match=r"longest cell edge h = (4\d|5\d)\.?\d* mm does "
                      r"not resolve the internal length length = 20 mm \(expected h <= 1.5 x "
                      r"length"):
        build(sand(), h=40e-3, law_of=gradient)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)
        build(sand(), h=10e-3, law_of=gradient)


def test_a_users_own_nonlocal_law_has_a_consistent_block_jacobian():
    """A hand-written law (gradient_cases.SofteningMises) through the same coupling: the whole
    column plastic and hardening, the weak row ahead, ε̄ ≠ εp; blocks to 1e-6."""
    from dataclasses import replace

    from gradient_cases import SofteningMises, column

    G = 1e6
    law = SofteningMises(E=2 * G, nu=0.0, sigma_y=1e3, H1=0.5 * G, eps1=1.0, H2=-G, g=0.1 * G,
                         length=0.05)
    problem, top = column(law, 40, replace(law, sigma_y=0.95e3))
    for k in range(1, 6):
        top.value = 4.8e-4 + 5e-5 * k
        assert problem.solve(1.0).converged
        problem.commit()
    fields = problem.point_fields()
    assert fields["plastic"].min() == 1.0
    assert np.ptp(fields["eps_p"] - fields["eps_s_nonlocal"]) > 1e-6
    errors, plastic = fd_blocks(problem, np.random.default_rng(2))
    assert plastic == 1.0
    assert max(errors) < 1e-6, errors
