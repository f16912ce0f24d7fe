"""A problem's own solver of the [u, ε̄] block tangent (`PlasticityProblem(linear_solver=...)`,
`fem.block_solvers`): the field split and GAMG with the constant field take MUMPS's Newton path,
their inner options pass through, and the names are refused where they do not apply."""
import numpy as np
import pytest

from compression import build, run, sand
from fenics_granular.errors import ParameterError
from gradient_parallel import gradient

pytestmark = [pytest.mark.dolfinx,
              pytest.mark.filterwarnings("ignore::fenics_granular.errors.ResolutionWarning")]
STRAIN, STEPS = 0.03, 6        # past yield: most points plastic, the field non-uniform


def history(**kw):
    """Reactions and Newton counts of the weak-disc sample to εa = 3 % (20 mm mesh, 6 steps),
    and the problem's KSP."""
    sample, problem, platens = build(sand(), h=20e-3, weak=0.8, law_of=gradient, **kw)
    out = []
    run(sample, problem, platens, STRAIN, STEPS, lambda k, res: out.append(
        (problem.reaction(platens.top_facets, 1), res.iterations, res.linear_iterations)))
    reactions, newton, linear = (np.array(c) for c in zip(*out))
    return reactions, newton, linear, problem.linear_solver


@pytest.fixture(scope="module")
def mumps():
    return history()


@pytest.mark.parametrize("name", ["fieldsplit", "gamg-field"])
def test_a_krylov_block_solver_takes_mumps_newton_path(mumps, name):
    """GMRES to ksp_rtol = 1e-8 is an inexact Newton step whose error stays below the stopping
    test (block_solvers): the same Newton counts and reactions to 1e-8 of MUMPS's (measured
    2e-15 and 4e-15), with 75–98 GMRES iterations per Newton iteration here."""
    r_ref, n_ref, _, _ = mumps
    reactions, newton, linear, ksp = history(linear_solver=name)
    assert ksp.getType() == "gmres"
    assert ksp.getPC().getType() == ("fieldsplit" if name == "fieldsplit" else "gamg")
    assert list(newton) == list(n_ref)
    assert (linear >= newton).all() and linear.sum() > 2 * newton.sum()
    assert np.abs(reactions - r_ref).max() < 1e-8 * np.abs(r_ref).max()


def test_the_split_inner_options_pass_through(mumps):
    """petsc_options reach the split's inner solvers (``fieldsplit_`` options): BoomerAMG on u
    instead of GAMG (43–54 GMRES iterations per Newton iteration against 78–98), with the path
    unchanged."""
    r_ref, n_ref, _, _ = mumps
    reactions, newton, _, ksp = history(linear_solver="fieldsplit",
                                        petsc_options={"fieldsplit_u_pc_type": "hypre"})
    inner = dict(zip(("u", "e"), ksp.getPC().getFieldSplitSubKSP()))
    assert inner["u"].getPC().getType() == "hypre"
    assert inner["e"].getPC().getType() == "hypre"
    assert list(newton) == list(n_ref)
    assert np.abs(reactions - r_ref).max() < 1e-8 * np.abs(r_ref).max()


@pytest.mark.parametrize("law_of, name, message", [
    (gradient, "superlu", "linear_solver = 'superlu' is not allowed"),
    (None, "fieldsplit", "for a problem without a nonlocal field"),
])
def test_bad_linear_solvers_are_refused_by_name(law_of, name, message):
    with pytest.raises(ParameterError, match=message):
        build(sand(), h=40e-3, law_of=law_of, linear_solver=name)
