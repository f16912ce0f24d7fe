"""`bench tangent` on a coarse checkpoint of the gradient scene (16 mm, to εa = 4 %, the band
forming): the iterative solvers give MUMPS's solution of the same system to the accuracy their
ksp_rtol implies, the tables are printed, and Newton keeps MUMPS's iteration count.

The bound: GMRES here is right-preconditioned, so it stops on the true residual,
‖b − A x_it‖ <= rtol ‖b‖.  For any two approximate solutions x_it, x_d of A x = b,
‖x_it − x_d‖ = ‖A⁻¹((A x_it − b) − (A x_d − b))‖ <= (‖r_it‖ + ‖r_d‖) / σ_min(A),
with σ_min the smallest singular value (computed densely: the system has 613 unknowns).
So ‖x_it − x_d‖ <= (rtol ‖b‖ + ‖r_d‖) / σ_min, MUMPS's own residual ‖r_d‖ ~ 1e-13 ‖b‖.
"""
import warnings

import numpy as np
import pytest

from fenics_granular import bench_tangent as bt
from fenics_granular.cli import main
from fenics_granular.fem.block_solvers import SOLVERS, BlockSolver
from fenics_granular.studies.runs import scene_variant

pytestmark = [pytest.mark.dolfinx]

RTOL = 1e-10   # the bench's 1e-8 gives a bound (r/σ_min) above 1 % of ‖x‖ where the 16 mm
               # system is worse conditioned (Debian 13, every point plastic): test tighter


def test_the_cli_names_every_block_solver():
    """`bench tangent` lists its solvers without importing PETSc (bench.py imports it for its
    options): the list must be `fem.block_solvers.SOLVERS`' own, in its order."""
    assert bt.SOLVER_NAMES == tuple(SOLVERS)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A 16 mm run of the gradient scene to εa = 4 % (20 steps): its checkpoint folder."""
    from mpi4py import MPI

    from fenics_granular.scenes.plane_strain.run import PlaneStrainRun
    from fenics_granular.scenes.plane_strain.setup import PlaneStrainSetup

    tmp = tmp_path_factory.mktemp("tangent")
    scene = scene_variant(tmp / "coarse.toml", base="plane_strain_gradient",
                          sample={"mesh_size_mm": 16.0},
                          loading={"axial_strain": 0.04, "steps": 20,
                                   "pseudo_duration": 40.0 * 0.04 / 0.085},
                          output={"frames": 1})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # ResolutionWarning: 16 mm does not resolve ℓ
        run = PlaneStrainRun(PlaneStrainSetup.from_scene(str(scene)), tmp / "out",
                             MPI.COMM_WORLD, quiet=True)
        run.start(False)
        while not run.loading.finished(run.t):
            if run.advance():
                run.record_step()
    run.lock.release()
    return scene, tmp / "out" / "checkpoint"


@pytest.fixture(scope="module")
def system(checkpoint):
    scene, folder = checkpoint
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        specimen, dt = bt.restore(str(scene), folder, _world())
    A, b, plastic = bt.newton_system(specimen.problem, dt)
    return specimen, dt, A, b, plastic


def _world():
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _dense(A):
    """A as a numpy array (A itself unchanged)."""
    from petsc4py import PETSc

    D = A.convert("dense", PETSc.Mat())
    out = D.getDenseArray().copy()
    D.destroy()
    return out


def _solve(name, specimen, A, b):
    solver = BlockSolver(name, A, specimen.V, RTOL)
    x = b.duplicate()
    try:
        solver.set_up()
        solver.ksp.solve(b, x)
        ok = solver.ksp.getConvergedReason() > 0
    finally:
        solver.destroy()
    r = b.duplicate()
    A.mult(x, r)
    r.aypx(-1.0, b)                                   # b − A x, computed here, not by the KSP
    return ok, x.array.copy(), r.norm()


def test_iterative_solutions_are_mumps_within_the_bound_of_ksp_rtol(system):
    specimen, _, A, b, plastic = system
    assert plastic > 0.05                              # the band's points are active
    _, x_d, r_d = _solve("mumps", specimen, A, b)
    assert r_d <= 1e-10 * b.norm()
    sigma_min = np.linalg.svd(_dense(A), compute_uv=False)[-1]
    for name in bt.SOLVER_NAMES[1:]:
        ok, x_it, r_it = _solve(name, specimen, A, b)
        if name.startswith("fieldsplit"):
            assert ok, name                            # the split is the recommended tool
        if not ok:
            continue
        assert r_it <= RTOL * b.norm() * (1 + 1e-6), name
        bound = (r_it + r_d) / sigma_min
        error = np.linalg.norm(x_it - x_d)
        assert error <= bound, name
        assert bound < 1e-2 * np.linalg.norm(x_d)      # and the bound says something


def test_the_bench_prints_its_tables_and_newton_keeps_its_iterations(system, capsys):
    specimen, dt, _, _, _ = system
    rows, steps = bt.bench(specimen, dt, ["mumps", "fieldsplit", "fieldsplit-hypre"], RTOL,
                           True, print)
    out = capsys.readouterr().out
    assert "bench tangent: 1 rank(s), h = 16 mm" in out
    assert out.count("| solver |") == 2
    assert [r["solver"] for r in rows] == ["mumps", "fieldsplit", "fieldsplit-hypre"]
    for r in rows:
        assert f"| {r['solver']} |" in out and r["converged"] == "yes"
        assert r["peak [MB/rank]"] >= r["own [MB/rank]"] >= 0
    mumps = steps[0]
    assert mumps["converged"] == "yes"
    # forcing term 1e-8 << the stopping test's 1e-10 f_ref over the last-but-one residual
    for s in steps[1:]:
        assert s["converged"] == "yes" and s["Newton its"] == mumps["Newton its"], s


@pytest.mark.parametrize("argv, message", [
    (["--checkpoint", "/no/such/folder"], "--checkpoint = '/no/such/folder' is not allowed"),
    (["--ksp-rtol", "0"], "--ksp-rtol = 0.0 is not allowed; expected in (0, 1)"),
])
def test_bad_input_is_refused_by_name(argv, message, checkpoint, capsys):
    if "--checkpoint" not in argv:
        argv = argv + ["--checkpoint", str(checkpoint[1])]
    assert main(["bench", "tangent", *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_checkpoint_of_another_scene_is_refused(checkpoint, capsys):
    assert main(["bench", "tangent", "--scene", "plane_strain_gradient",
                 "--checkpoint", str(checkpoint[1])]) == 2
    err = capsys.readouterr().err
    assert "is not allowed with --scene plane_strain_gradient" in err and "steps" in err


def test_the_predicted_system_is_where_newton_starts(system):
    """`PlasticityProblem.predict` is the first iterate of `solve`: the same residual."""
    specimen, dt, _, b, _ = system
    problem = specimen.problem
    x = problem.predict(dt)
    r0 = problem.residual_vector(x).norm()
    res = problem.solve(dt)
    problem.reject()
    assert res.converged and res.iterations >= 2
    assert res.residual_norms[0] == pytest.approx(r0, rel=1e-12)
    assert r0 == pytest.approx(b.norm(), rel=1e-12)     # the system the first tests solved
