"""`bench limit-loads`: the collapse problems of `studies.limit_loads` on refined meshes, the
error of each plateau against its closed form next to the run time, Newton's effort, failed steps
and the ellipticity at the end; then the cylinder and the wall with the regularised (gradient)
law on their finest meshes beside the local law's."""
from __future__ import annotations

from functools import partial

from ..material.gradient import GradientLaw
from .limit_loads import BT, active_wall, cavity, punch

BENCH = [("cavity", dict(h=h)) for h in (10e-3, 5e-3, 2.5e-3)] + \
        [("active_wall", dict(h=h)) for h in (0.25, 0.125, 0.0625)] + \
        [("punch", dict(h_edge=h, petsc_options=o)) for h in (0.05, 0.02, 0.01, 0.005)
         for o in (None, BT)]
PROBLEMS = {"cavity": cavity, "active_wall": active_wall, "punch": punch}

# The regularised rows: the cylinder and the wall on their finest meshes with the gradient law
# (`material.gradient`) at ℓ = h, the smallest length these meshes resolve (longest edges
# 1.44–1.45 h <= 1.5 ℓ; the wall's plateau does not depend on ℓ, the cylinder's rises with it).
REGULARISED = (("cavity", 2.5e-3), ("active_wall", 0.0625))          # (problem, h = ℓ [m])
# g [-] must exceed the cone's short-wave deficit in every state reached, or the field does not
# regularise (the old g = 8 failed 46 wall steps).  μ = 1, β = 0.5: det A of the tangent at
# fixed ε̄ turns positive at g ≈ 0.034 G/|p| (continuum), 371 at the wall's surface for
# E/|p| = 10⁴; the deficit scales with E/|p|.  docs/internal_length.md, "Limit loads".
GRADIENT_MODULUS = 500.0


def regularised(length, g=GRADIENT_MODULUS):
    """The `law_of` of the problems for the gradient law of their cone: ℓ = `length` [m]."""
    return partial(GradientLaw, length=length, g=g)


def bench(say, E_over_p=(1e3, 1e5), kinds=("proportional", "varying"), beta=0.5, scheme="implicit"):
    """Error of the plateau against the closed form next to the run time, per mesh, and the
    ellipticity at the end (`limit_loads._ellipticity`: < 0 past loss of ellipticity); rank 0 prints
    through `say`.  `beta`: the dilatancy of the two cone problems (μ = 1; β → μ is the
    associative limit, where det A at collapse → 0); `scheme`: their integration (`SCHEMES`)."""
    from mpi4py import MPI

    rank0 = MPI.COMM_WORLD.rank == 0
    header = f"{'problem':12s} {'h [m]':>9s} {'E/|p|':>7s} {'loop':15s} {'error %':>8s} " \
             f"{'steps':>5s} {'its':>5s} {'max':>3s} {'failed':>6s} {'wall s':>7s} {'det A':>9s}"
    if rank0:
        say(f"cylinder and wall: cone μ = 1, β = {beta:g}, {scheme}; punch: von Mises")
        say(header)
    for name, kw in BENCH:
        # the weightless punch from a stress-free start scales with σy/E: one stiffness is all of
        # them
        for E in E_over_p[:1] if name == "punch" else E_over_p:
            for kind in kinds:
                cone_kw = {} if name == "punch" else {"beta": beta, "scheme": scheme}
                r = PROBLEMS[name](E_over_p=E, kind=kind, steps=30, **cone_kw, **kw)
                if rank0:
                    loop = kind + (" bt" if kw.get("petsc_options") else "")
                    say(f"{name:12s} {r['h_m']:9.4g} {E:7.0e} {loop:15s} {100 * r['error']:+8.3f} "
                        f"{r['steps']:5d} {r['mean_iterations']:5.2f} {r['max_iterations']:3d} "
                        f"{r['failed_steps']:6d} {r['wall_time_s']:7.2f} {r['det_min']:+9.1e}")
    bench_regularised(say, beta)
    return 0


def bench_regularised(say, beta=0.5, E_over_p=1e4):
    """The `REGULARISED` rows, backward Euler, equal increments: the local law, then the gradient
    law with its plateau against the closed form and against the local law's (det A: of the
    tangent at fixed ε̄ for the gradient law, the short waves)."""
    from mpi4py import MPI

    rank0 = MPI.COMM_WORLD.rank == 0
    if rank0:
        say(f"regularised: cone μ = 1, β = {beta:g}, E/|p| = {E_over_p:g}, implicit, "
            f"gradient law ℓ = h, g = {GRADIENT_MODULUS:g}")
        say(f"{'problem':12s} {'h [m]':>9s} {'law':8s} {'error %':>8s} {'vs local %':>10s} "
            f"{'steps':>5s} {'its':>5s} {'max':>3s} {'failed':>6s} {'wall s':>7s} {'det A':>9s}")
    for name, h in REGULARISED:
        local = PROBLEMS[name](h=h, E_over_p=E_over_p, beta=beta)
        for law, r in (("local", local), ("gradient", PROBLEMS[name](
                h=h, E_over_p=E_over_p, beta=beta, law_of=regularised(h)))):
            if rank0:
                say(f"{name:12s} {h:9.4g} {law:8s} {100 * r['error']:+8.3f} "
                    f"{100 * (r['plateau'] / local['plateau'] - 1):+10.3f} {r['steps']:5d} "
                    f"{r['mean_iterations']:5.2f} {r['max_iterations']:3d} {r['failed_steps']:6d} "
                    f"{r['wall_time_s']:7.2f} {r['det_min']:+9.1e}")
