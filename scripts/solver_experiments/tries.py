"""Count every `PlasticityProblem.solve` of a run — accepted and failed tries — for the
experiment scripts of this folder: `STATS = count_tries()` before the run, print it after."""
import numpy as np
from petsc4py import PETSc

import fenics_granular.fem.problem as P

R = PETSc.SNES.ConvergedReason


def count_tries():
    """Patch `PlasticityProblem.solve` to add up tries and Newton iterations (those of failed
    tries apart); returns the dict it fills."""
    stats = {"tries": 0, "iterations": 0, "failed_iterations": 0}
    orig = P.PlasticityProblem.solve

    def solve(self, dt, *a, **k):
        r = orig(self, dt, *a, **k)
        stats["tries"] += 1
        stats["iterations"] += r.iterations
        stats["failed_iterations"] += 0 if r.converged else r.iterations
        return r

    P.PlasticityProblem.solve = solve
    return stats


def stop_reason(problem, it, norm, max_it):
    """The SNES-like tests of the experiments' own Newton loops on ‖r‖ = `norm` at iteration
    `it` (the norm is appended to the problem's log): a PETSc reason, or None to go on."""
    if not np.isfinite(norm):
        problem._norms.append(float("nan"))
        return R.DIVERGED_FNORM_NAN
    problem._norms.append(float(norm))
    if norm <= problem.tolerance and it > 0:
        return R.CONVERGED_FNORM_ABS
    if it == max_it:
        return R.DIVERGED_MAX_IT
    if it > 0 and norm > 1e4 * max(problem._norms[0], problem.tolerance) and norm > problem.force_scale:
        return R.DIVERGED_DTOL
    return None


def run_with(iterate, mesh_mm, out, model=None, stats=()):
    """The default plane-strain scene at `mesh_mm` into `out` with `iterate(problem)` as the
    Newton loop of every step without an `IndirectControl` (those keep the plugin's), counting
    the tries; prints them and the dicts `stats` at the end (rank 0)."""
    from mpi4py import MPI

    from fenics_granular.cli import main
    orig = P.PlasticityProblem._iterate
    P.PlasticityProblem._iterate = lambda self, control: (orig(self, control) if control is not None
                                                          else iterate(self))
    tries = count_tries()
    main(["plane-strain", "--out", out, "--mesh-size", mesh_mm, "--quiet", *(["--model", model] if model else [])])
    if MPI.COMM_WORLD.rank == 0:
        print({k: v for d in (tries, *stats) for k, v in d.items()})


def run_scene_with_solve(solve, stats, argv):
    """The plane-strain scene with `solve` in place of `PlasticityProblem.solve` (call the
    original as `P.PlasticityProblem.solve` captured before this), counting the tries; `argv`
    go to `plane-strain`; prints the counts and the dict `stats` (rank 0); exits with the run's
    code."""
    import sys

    from mpi4py import MPI

    from fenics_granular.cli import main
    P.PlasticityProblem.solve = solve
    tries = count_tries()
    code = main(["plane-strain", *argv])
    if MPI.COMM_WORLD.rank == 0:
        print({**tries, **stats})
    sys.exit(code)


class implex_laws:
    """Every zone of `problem` with its law in the `material.Implex` form inside the block."""

    def __init__(self, problem):
        self.zones = problem.points.zones

    def __enter__(self):
        from fenics_granular.material import Implex
        self.bases = [z.law for z in self.zones]
        for z in self.zones:
            z.law = Implex(z.law)

    def __exit__(self, *exc):
        for z, base in zip(self.zones, self.bases):
            z.law = base
