"""`bench tangent`: linear solvers of the regularised tangent, for runs that outgrow one node.

From a checkpoint of the gradient scene (``--checkpoint DIR``: read only, written on any rank
count) the converged state is restored, the next load step predicted (the last increment
extrapolated, so the band's plastic points are active) and the Newton system J δ = r of that
predicted state formed: the [u, ε̄] block matrix.  That one system is solved by each solver of
`fem.block_solvers.SOLVERS` (MUMPS LU, the default, is the reference):

- KSP iterations to ‖r − J δ‖ <= ksp_rtol ‖r‖ (the true residual: GMRES is right-
  preconditioned) and whether it converged;
- set-up time, first (MUMPS's analysis, GAMG's graph and hierarchy) and repeated on the same
  matrix (what every further Newton iteration pays: MUMPS's numeric factorisation alone), and
  solve time;
- the peak resident memory during set-up + solve, and the part of it above what the process
  held before (the solver's own), per rank;
- the true relative residual and the distance of δ to MUMPS's δ.

Then (unless --no-newton) the whole Newton solve of that step with each solver that solved
the system (one that did not fails Newton's first iteration alike): iterations,
linear iterations, wall time and the residual norms (the quadratic tail).  Times and memory
are the maximum over ranks; the rank count is printed.

ksp_rtol (default 1e-8): a Newton step solved to ‖r − J δ‖ <= η ‖r‖ is an inexact Newton step
with forcing term η, so ‖r_{k+1}‖ <~ η ‖r_k‖ + C ‖r_k‖².  The scene's Newton stops at
‖r‖ <= 1e-10 f_ref and starts from a predictor with ‖r_0‖ ~ 1e-2 f_ref, so with η = 1e-8 the
η-term is at most 1e-10 f_ref (the stopping test itself) at the first iteration and ~1e-15
f_ref at the last (‖r‖ ~ 1e-7 f_ref before it): Newton takes MUMPS's iterations (measured:
the same residual history at 2 and 1 mm).  A looser η saves Krylov iterations (at 2 mm η =
1e-6 kept the history, 1e-4 the count but not the last residual; docs/benchmarks.md).

Usage: mpirun -n 2 python3 -m fenics_granular bench tangent --scene plane_strain_gradient \\
           --checkpoint OUT/checkpoint [--solvers mumps gamg ...] [--ksp-rtol 1e-8] [--no-newton]
"""
import math
import time
from pathlib import Path

from .block_solver_names import NAMES as SOLVER_NAMES
from .errors import ParameterError, require


def add_arguments(parser):
    """The options of `bench tangent` (bench.add_arguments adds them to the shared parser)."""
    parser.add_argument("--scene", default="plane_strain_gradient",
                        help="tangent: the scene (name or TOML path) of --checkpoint's run; "
                             "default plane_strain_gradient")
    parser.add_argument("--checkpoint", default=None, metavar="DIR",
                        help="tangent: a checkpoint folder of that scene (read only)")
    parser.add_argument("--solvers", nargs="+", default=list(SOLVER_NAMES),
                        choices=SOLVER_NAMES, metavar="NAME",
                        help=f"tangent: linear solvers, of {', '.join(SOLVER_NAMES)} (default "
                             "all; mumps is the reference and runs first)")
    parser.add_argument("--ksp-rtol", type=float, default=1e-8, metavar="ETA",
                        help="tangent: relative tolerance of the Krylov solvers (default 1e-8)")
    parser.add_argument("--no-newton", dest="newton", action="store_false",
                        help="tangent: skip the full Newton solve of the step with each solver")


def run(args):
    from mpi4py import MPI

    require("--checkpoint", args.checkpoint, args.checkpoint is not None
            and (Path(args.checkpoint) / "checkpoint.json").is_file(),
            "a checkpoint folder of the scene's run (holding checkpoint.json)")
    require("--ksp-rtol", args.ksp_rtol, 0 < args.ksp_rtol < 1, "in (0, 1)")
    comm = MPI.COMM_WORLD
    say = print if comm.rank == 0 else (lambda *a, **k: None)
    specimen, dt = restore(args.scene, Path(args.checkpoint), comm)
    bench(specimen, dt, args.solvers, args.ksp_rtol, args.newton, say)
    return 0


def restore(scene, folder, comm):
    """(Specimen at the checkpoint's committed state with the next step's boundary data, its
    `committed_strain` the checkpoint's εa; the step's dt).  Refused by name when the checkpoint
    is not of `scene` (at the checkpoint's mesh size) or not under axial control."""
    from .scenes.plane_strain.loading import Loading
    from .scenes.plane_strain.restart import differences
    from .scenes.plane_strain.setup import PlaneStrainSetup
    from .scenes.plane_strain.specimen import Specimen
    from .stepping.restart_files import Checkpoint, read_meta

    meta = read_meta(folder)
    saved = meta.get("run")
    require("--checkpoint", str(folder), saved is not None, "a checkpoint that records its scene")
    h = None if saved["identity"].get("mesh_file") else 1e3 * saved["identity"]["h"]
    setup = PlaneStrainSetup.from_scene(scene, mesh_size_mm=h)
    diff = differences(saved["identity"], setup.identity())
    if diff:
        shown = "; ".join(f"{k}: {a!r} there, {b!r} here" for k, a, b in diff[:4])
        raise ParameterError(f"--checkpoint = '{folder}' is not allowed with --scene {scene}: "
                             f"{shown}; expected a checkpoint of that scene's run")
    require("--scene", scene, bool(setup.gradient), "a scene with an internal length "
            "([gradient]): the bench measures the [u, eps_bar] block tangent")
    require("--checkpoint", str(folder), meta["loading"]["mode"] == "axial",
            "a checkpoint under axial control")
    specimen = Specimen(setup, comm)
    _, arrays = Checkpoint(folder, comm).load_last()
    specimen.problem.restore(arrays)
    Loading(specimen).load_meta(meta)
    specimen.committed_strain = specimen.axial_strain()
    dt = float(meta["control"]["dt"])
    t = meta["time"] + dt - meta["loading"]["t_shift"]
    specimen.platens.top.value = setup.top_displacement(t)
    return specimen, dt


def bench(specimen, dt, solvers, rtol, newton, say):
    """Measure `solvers` on the predicted Newton system of the next step; print the tables;
    returns (linear rows, Newton rows) as lists of dicts (rank 0 prints, all ranks return)."""
    problem = specimen.problem
    comm = problem.comm
    solvers = ["mumps"] + [s for s in solvers if s != "mumps"]
    A, b, plastic = newton_system(problem, dt)
    nonzeros = int(A.getInfo()["nz_used"])               # summed over ranks
    say(f"bench tangent: {comm.size} rank(s), h = {1e3 * specimen.setup.h:g} mm, "
        f"{A.getSize()[0]} dofs (u {specimen.dofs}, eps_bar {A.getSize()[0] - specimen.dofs}), "
        f"{nonzeros} non-zeros; the step from eps_a = {100 * specimen.committed_strain:.2f} to "
        f"{100 * specimen.axial_strain():.2f} %, plastic points {100 * plastic:.0f} %; "
        f"ksp_rtol {rtol:g}")
    rows, reference = [], None
    for name in solvers:
        row, x = measure(name, problem, A, b, rtol, reference)
        reference = reference or x
        rows.append(row)
        if x is not reference:
            x.destroy()
    say(_table(rows))
    # a solver that failed the linear solve fails Newton's first iteration the same way
    steps = [newton_solve(r["solver"], problem, A, dt, rtol) for r in rows
             if r["converged"] == "yes"] if newton else []
    if steps:
        say(_table(steps))
    reference.destroy()
    b.destroy()
    return rows, steps


def newton_system(problem, dt):
    """(J, r, plastic fraction) at the predicted state of the next step (J: the problem's own
    matrix; r a new Vec)."""
    x = problem.predict(dt)
    b = problem.residual_vector(x)
    A = problem.jacobian(x)
    x.destroy()
    comm = problem.comm
    plastic = comm.allreduce(int((problem.current.regime > 0).sum())) / comm.allreduce(
        problem.rule.size)
    return A, b, plastic


def measure(name, problem, A, b, rtol, reference=None):
    """One solve of A δ = b with solver `name`: (table row, δ)."""
    from .fem.block_solvers import SOLVERS, BlockSolver
    from .memory import peak_since_reset_mb, reset_peak, resident_mb

    comm = problem.comm
    solver = BlockSolver(name, A, problem.V, rtol)
    ksp, x = solver.ksp, b.duplicate()
    try:
        comm.barrier()
        fresh = reset_peak()             # False: the peak is the process's, "own" unknown
        base = resident_mb() if fresh else math.nan
        t0 = time.perf_counter()
        solver.set_up()
        t1 = time.perf_counter()
        ksp.solve(b, x)
        t2 = time.perf_counter()
        peak = peak_since_reset_mb()
        its, reason = ksp.getIterationNumber(), ksp.getConvergedReason()
        A.assemble()                          # a new state of the same pattern: as Newton's next
        t3 = time.perf_counter()
        solver.set_up()
        repeat = time.perf_counter() - t3
    finally:
        solver.destroy()
    r = b.duplicate()
    A.mult(x, r)
    r.aypx(-1.0, b)
    row = {"solver": name, "method": SOLVERS[name][0], "converged": _reason(reason),
           "KSP its": its if name != "mumps" else "-",
           "set-up 1st [s]": _max(comm, t1 - t0), "set-up again [s]": _max(comm, repeat),
           "solve [s]": _max(comm, t2 - t1), "peak [MB/rank]": _max(comm, peak),
           "own [MB/rank]": _max(comm, peak - base), "residual": r.norm() / b.norm(),
           "step vs MUMPS": 0.0}
    if reference is not None:
        r.waxpy(-1.0, reference, x)
        row["step vs MUMPS"] = r.norm() / reference.norm()
    r.destroy()
    return row, x


def newton_solve(name, problem, A, dt, rtol):
    """The whole Newton solve of the step with solver `name` in the problem's SNES (then
    rejected, and the SNES's own KSP put back): a table row."""
    from .fem.block_solvers import BlockSolver

    solver = BlockSolver(name, A, problem.V, rtol)
    snes = problem.snes
    own = snes.getKSP()
    snes.setKSP(solver.ksp)
    try:
        problem.comm.barrier()
        t0 = time.perf_counter()
        res = problem.solve(dt)
        wall = time.perf_counter() - t0
    finally:
        problem.reject()
        snes.setKSP(own)
        solver.destroy()
    norms = [n / res.force_scale for n in res.residual_norms]
    return {"solver": name, "converged": "yes" if res.converged else res.reason_name,
            "Newton its": res.iterations,
            "linear its": res.linear_iterations if name != "mumps" else "-",
            "wall [s]": _max(problem.comm, wall),
            "residual / f_ref per iteration": " ".join(f"{n:.0e}" for n in norms),
            "order of the last": _order(norms)}


def _reason(reason):
    """"yes", or the KSP's reason (e.g. DIVERGED_ITS)."""
    from .fem.solver_setup import ksp_reason_name

    return "yes" if reason > 0 else ksp_reason_name(reason)


def _order(norms):
    """log(r_n/r_{n-1}) / log(r_{n-1}/r_{n-2}) of the last three norms (2: quadratic)."""
    if len(norms) < 3 or min(norms[-3:]) <= 0:
        return "-"
    a, b, c = norms[-3:]
    return f"{math.log(c / b) / math.log(b / a):.2f}" if b != a else "-"


def _max(comm, v):
    from mpi4py import MPI

    return comm.allreduce(float(v), op=MPI.MAX)


def _table(rows):
    from .tables import markdown

    return markdown(rows)
