"""Benchmarks (not tests): `bench plane-strain` times the FE plugin against its linear floor.

plane-strain: the §4.2 sample (80 × 140 mm, P2, smooth platens, a weak disc at mid-height of the
left side, rate-dependent sand), loaded into the plastic range.  Measured in one run on one
mesh: the time of one linear-elastic assemble + solve (matrix, right-hand side with the platen
lifting, the same PETSc solver), then the time per Newton iteration of the plastic steps and
its split into constitutive update (strain at the Gauss points + return map), assembly and
linear solve (itself split by PETSc's event log into numeric factorisation and triangular solves,
or preconditioner set-up and application for a Krylov method), and the peak memory per rank.
Ratio = time per Newton iteration / elastic assemble + solve; the solve is the floor, so the
goal is <= 1.1.  Under mpirun the rank count is printed and times are the
maximum over ranks.

The process's BLAS/LAPACK is printed first (MUMPS runs its dense kernels on it; the reference
netlib one costs 2.5×).  Forms are compiled and the factorisation's symbolic phase is paid
before anything is timed, so a cold JIT cache gives the ratio of a warm one.

limit-loads: the three collapse problems of `studies.limit_loads` (thick cylinder, Rankine's
active wall, Prandtl's punch with and without a backtracking line search) on refined meshes:
the error of the plateau against the closed form next to the run time, Newton iterations and
failed steps; then the cylinder and the wall on their finest meshes with the regularised
(gradient) law beside the local law.

tangent: linear solvers (MUMPS, GMRES + GAMG / BoomerAMG / a field split) of the gradient
scene's [u, eps_bar] tangent at a checkpoint's in-band state (`bench_tangent`).

peers: the thick cylinder of bleyerj/comet-fenicsx (the user's copy of its plasticity.py) and
the same problem through our API, side by side (`bench_peers`; dolfinx >= 0.8, docs/peers.md).

Usage: python3 -m fenics_granular bench plane-strain [--mesh-size MM] [--steps N]
       mpirun -n 2 python3 -m fenics_granular bench plane-strain \\
           --petsc "-ksp_type gmres -pc_type gamg"
       python3 -m fenics_granular bench limit-loads [--beta 0.95] [--scheme implex]
       python3 -m fenics_granular bench peers --peer PATH [--refined-h M] [--ranks 1 2]
       mpirun -n 2 python3 -m fenics_granular bench tangent --checkpoint OUT/checkpoint
"""
import shlex
import time

from .bench_tangent import add_arguments as tangent_arguments   # stdlib only at import
from .studies.limit_loads import SCHEMES      # numpy only at import (dolfinx inside its functions)

BENCHMARKS = {}   # name -> function(args)


def benchmark(name):
    def register(fn):
        BENCHMARKS[name] = fn
        return fn
    return register


def add_arguments(parser):
    parser.add_argument("name", choices=sorted(BENCHMARKS), help="which benchmark")
    parser.add_argument("--mesh-size", type=float, default=1.0, metavar="MM",
                        help="element size h in mm (plane-strain; default 1)")
    parser.add_argument("--steps", type=int, default=6, metavar="N",
                        help="measured load steps after one warm-up step (plane-strain; default 6)")
    parser.add_argument("--strain", type=float, default=1.2, metavar="PERCENT",
                        help="axial strain reached, in %% (plane-strain; default 1.2)")
    parser.add_argument("--degree", type=int, default=2, help="displacement degree (default 2)")
    parser.add_argument("--beta", type=float, default=0.5,
                        help="dilatancy β of the cone problems (limit-loads; friction μ = 1; "
                             "default 0.5)")
    parser.add_argument("--scheme", choices=SCHEMES, default="implicit",
                        help="integration of the cone problems (limit-loads): backward Euler in "
                             "the Newton loop, or IMPL-EX (material.Implex); default implicit")
    parser.add_argument("--peer", default=None, metavar="PATH",
                        help="peers: the peer's plasticity.py (bleyerj/comet-fenicsx, "
                             "tours/nonlinear_problems/plasticity; see docs/peers.md)")
    parser.add_argument("--refined-h", type=float, default=0.0072, metavar="M",
                        help="peers: the refined mesh size in m (default 0.0072: about 1e5 dofs)")
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2], metavar="N",
                        help="peers: rank counts (default 1 2)")
    parser.add_argument("--petsc", default="", metavar="OPTIONS",
                        help='PETSc options for the Newton solver, '
                             'e.g. "-ksp_type gmres -pc_type gamg"')
    tangent_arguments(parser)


def run(args):
    return BENCHMARKS[args.name](args)


def _specimen(h_mm, degree, petsc_options):
    """The bench's sample, built by the plane-strain scene's `Specimen`: the scene's geometry,
    stresses and platens with the material the bench has always measured — Eq 2.9 sand
    (β* = tan 15°, εs* = 0.02; the scene's E, ν, μ̄l, μ̄u, ε̇s*), a weak disc of radius 8 mm with
    μ̄l and μ̄u times 0.9, on gmsh's default (frontal-Delaunay) mesh."""
    import math
    from dataclasses import replace

    from mpi4py import MPI

    from .material import PeakDilatancy, Material
    from .scenes.plane_strain.setup import PlaneStrainSetup
    from .scenes.plane_strain.specimen import Specimen

    sand = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                    dilatancy=PeakDilatancy(math.tan(math.radians(15.0)), 0.02))
    setup = replace(PlaneStrainSetup.from_scene("plane_strain", "rate-dependent", h_mm),
                    material=sand, weak=replace(sand, mu_l=0.9 * sand.mu_l, mu_u=0.9 * sand.mu_u),
                    disc_radius=0.008, degree=degree, mesh_algorithm="frontal-delaunay")
    return Specimen(setup, MPI.COMM_WORLD, petsc_options)


@benchmark("material")
def material(args):
    """Points per second of the vectorised return map + tangent (pure numpy, one core)."""
    from .bench_material import run as run_material
    return run_material(args)


@benchmark("plane-strain")
def plane_strain(args):
    from .errors import require
    from .fem.petsc_options import options_from_argv
    from .memory import peak_memory_per_rank

    require("--mesh-size", args.mesh_size, args.mesh_size > 0, "> 0 (mm)")
    require("--steps", args.steps, args.steps >= 1, ">= 1")
    opts = options_from_argv(shlex.split(args.petsc))
    specimen = _specimen(args.mesh_size, args.degree, opts)
    sample, problem, platens = specimen.sample, specimen.problem, specimen.platens
    comm = problem.comm
    say = print if comm.rank == 0 else (lambda *a, **k: None)
    ndofs = problem.V.dofmap.index_map.size_global * problem.V.dofmap.index_map_bs
    cells = comm.allreduce(problem.rule.n_cells)
    say(f"bench plane-strain: {comm.size} rank(s), h = {args.mesh_size:g} mm, P{args.degree}, "
        f"{cells} cells, {ndofs} dofs, {comm.allreduce(problem.rule.size)} Gauss points")
    say(f"  solver: {problem.snes.getType()} + {problem.snes.getKSP().getType()}/"
        f"{problem.snes.getKSP().getPC().getType()}")
    _say_blas(say)

    elastic = _elastic_reference(problem, platens, sample, comm)
    events = _PetscEvents()
    its, linear, totals, steps, wall, cpu = _plastic_steps(problem, platens, sample, args, say,
                                                           events)
    events = events.since()
    if not its:
        say("  no Newton iteration measured")
        return 1
    after = _elastic_reference(problem, platens, sample, comm)
    elastic_its = elastic[2]
    elastic, elastic_cpu = 0.5 * (elastic[0] + after[0]), 0.5 * (elastic[1] + after[1])
    say(f"  linear-elastic assemble + solve: {elastic:.4f} s wall, {elastic_cpu:.4f} s CPU "
        f"(median of 3 after a warm-up, mean of before and after the plastic steps)")
    wall, cpu = comm.allreduce(wall, op=_mpi_max()), comm.allreduce(cpu, op=_mpi_max())
    totals = {k: comm.allreduce(v, op=_mpi_max()) for k, v in totals.items()}
    per_it = wall / its
    plastic = (comm.allreduce(int((problem.current.regime > 0).sum()))
               / comm.allreduce(problem.rule.size))
    say(f"  Newton: {len(steps)} steps, {its} iterations, {its / len(steps):.2f} per step {steps}; "
        f"plastic points at the end: {100 * plastic:.0f} %; {linear / its:.1f} linear iterations "
        f"per Newton iteration (elastic solve: {elastic_its})")
    say(f"  time per Newton iteration: {per_it:.4f} s (step wall time / iterations; the final "
        f"residual check of each step included)")
    for key, v in totals.items():
        say(f"    {key:<13s} {v / its:.4f} s/iteration  ({100 * v / wall:5.1f} %)")
        if key == "solve":
            for name, (t, n) in events.items():
                say(f"      {name:<16s} {t / its:.4f} s/iteration  ({100 * t / wall:5.1f} %, {n} "
                    "calls)")
    say(f"  ratio (time per Newton iteration) / (elastic assemble + solve): {per_it / elastic:.3f} "
        f"wall, {cpu / its / elastic_cpu:.3f} CPU  (goal <= 1.1; CPU time is the steadier figure "
        "on a shared machine)")
    memory = peak_memory_per_rank(comm)
    say(f"  peak resident memory per rank: {', '.join(f'{m:.0f}' for m in memory or [])} MB")
    return 0


class _PetscEvents:
    """Time spent in PETSc's own events since `reset()` (max over ranks): the linear solve split
    into symbolic and numeric factorisation and triangular solves (direct: the symbolic phase is
    paid in the warm-up and reused while the sparsity pattern stays) or preconditioner set-up,
    preconditioner application and mat-vecs (Krylov)."""

    DIRECT = {"MatLUFactorSym": "symbolic factor.", "MatLUFactorNum": "factorisation",
              "MatSolve": "triangular solve"}
    KRYLOV = {"PCSetUp": "PC set-up", "PCApply": "PC apply", "MatMult": "mat-vec"}

    def __init__(self):
        from petsc4py import PETSc

        PETSc.Log.begin()
        self._events = {k: PETSc.Log.Event(k) for k in {**self.DIRECT, **self.KRYLOV}}
        self.reset()

    def reset(self):
        self._start = self._read()

    def _read(self):
        info = {k: e.getPerfInfo() for k, e in self._events.items()}
        return {k: (i["time"], i["count"]) for k, i in info.items()}

    def since(self):
        """{label: (seconds, calls)}: the direct split when a factorisation ran, else the Krylov
        one."""
        from mpi4py import MPI

        now = self._read()
        direct = now["MatLUFactorNum"][1] > self._start["MatLUFactorNum"][1]
        names = self.DIRECT if direct else self.KRYLOV
        return {label: (MPI.COMM_WORLD.allreduce(now[k][0] - self._start[k][0], op=MPI.MAX),
                        now[k][1] - self._start[k][1]) for k, label in names.items()}


def _say_blas(say):
    from .blas import loaded_blas

    libs, reference = loaded_blas()
    say(f"  BLAS/LAPACK loaded: {', '.join(libs) or 'unknown (no /proc/self/maps)'}")
    if reference:
        say("  WARNING: this is the reference (netlib) BLAS/LAPACK: MUMPS runs about 2.5x slower; "
            "install libopenblas0-serial (scripts/setup.sh does)")


@benchmark("limit-loads")
def limit_loads(args):
    from .studies.limit_load_bench import bench

    return bench(print, beta=args.beta, scheme=args.scheme)


@benchmark("tangent")
def tangent(args):
    from .bench_tangent import run as run_tangent
    return run_tangent(args)


@benchmark("peers")
def peers(args):
    from .bench_peers import run as run_peers
    return run_peers(args)


def _plastic_steps(problem, platens, sample, args, say, events):
    """Load to --strain in --steps + 1 equal steps over unit time; (Newton iterations, linear
    iterations, {constitutive, assembly, solve} times [s], iterations per step, wall [s], CPU [s])
    summed over the measured steps of this rank."""
    # step 0 is a warm-up (tangent predictor, symbolic factorisation of the tangent's pattern);
    # steps 1..N are measured
    its, linear, totals, steps, wall, cpu = 0, 0, {"constitutive": 0.0, "assembly": 0.0,
                                                   "solve": 0.0}, [], 0.0, 0.0
    for k in range(args.steps + 1):
        platens.top.value = -args.strain / 100 * (k + 1) / (args.steps + 1) * sample.height
        t0, c0 = time.perf_counter(), time.process_time()
        res = problem.solve(1.0 / (args.steps + 1))
        elapsed, elapsed_cpu = time.perf_counter() - t0, time.process_time() - c0
        if not res.converged:
            say(f"  step {k}: not converged ({res.reason_name}, {res.return_map_failures} "
                f"return-map failures); stopping")
            break
        problem.commit()
        if k == 0:
            say(f"  warm-up step: {res.iterations} iterations, {elapsed:.4f} s")
            events.reset()
            continue
        wall += elapsed
        cpu += elapsed_cpu
        its += res.iterations
        linear += res.linear_iterations
        for key in totals:
            totals[key] += res.times.get(key, 0.0)
        steps.append(res.iterations)
    return its, linear, totals, steps, wall, cpu


def _elastic_reference(problem, platens, sample, comm, repeats=3):
    """(wall, CPU) median time and linear iterations of assemble (matrix + lifted rhs) + solve of
    an elastic step, after one warm-up (compilation and symbolic factorisation are paid once, as in
    Newton)."""
    import numpy as np
    import ufl
    from petsc4py import PETSc

    import dolfinx.fem
    import dolfinx.fem.petsc

    from .fem import compat, solver_setup
    from .fem.equations import mandel_strain

    C = problem.points.zones[0].C          # the in-plane elastic block of the first zone's law
    V = problem.V
    du, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    a = dolfinx.fem.form(ufl.inner(ufl.dot(ufl.as_matrix(C.tolist()), mandel_strain(du)),
                                   mandel_strain(v)) * problem.rule.dx)
    L = dolfinx.fem.form(ufl.inner(dolfinx.fem.Constant(V.mesh, PETSc.ScalarType((0.0, 0.0))),
                                   v) * ufl.dx)
    A = dolfinx.fem.petsc.create_matrix(a)
    A.setNearNullSpace(solver_setup.rigid_body_modes(V))
    b = dolfinx.fem.petsc.create_vector(L)
    x = b.duplicate()
    ksp = solver_setup.create_ksp(comm, problem.options, check_spelling=True)
    top = platens.top.value.copy()
    platens.top.value = -1e-3 * sample.height
    times = []
    for _ in range(repeats + 1):
        comm.barrier()
        t0, c0 = time.perf_counter(), time.process_time()
        A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(A, a, problem.bcs)
        A.assemble()
        with b.localForm() as loc:
            loc.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, L)
        compat.apply_lifting(b, [a], [problem.bcs], [], 1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, problem.bcs)
        ksp.setOperators(A)
        ksp.solve(b, x)
        times.append([comm.allreduce(time.perf_counter() - t0, op=_mpi_max()),
                      comm.allreduce(time.process_time() - c0, op=_mpi_max())])
    platens.top.value = top
    wall, cpu = np.median(np.array(times[1:]), axis=0)
    return float(wall), float(cpu), ksp.getIterationNumber()


def _mpi_max():
    from mpi4py import MPI

    return MPI.MAX
