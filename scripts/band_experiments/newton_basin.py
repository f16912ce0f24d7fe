"""How close must Newton start to converge fast?  The step after a checkpoint of the gradient
scene, solved from u_pred + t (u_sol − u_pred) for several t (u_pred: the scene's extrapolated
predictor, u_sol: the step's solution; the field ε̄ likewise).

If the count stays high for t close to 1, no better predictor lowers it: the iterations are
spent sorting out which points flow, not in closing the distance (docs/internal_length.md,
"What sets Newton's count after the peak").

    PYTHONPATH=. mpirun -n 2 python3 scripts/band_experiments/newton_basin.py CHECKPOINT_DIR \
        [--scene plane_strain_gradient] [--t 0.5 0.9 0.99]
"""
import argparse
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_granular.bench_tangent import restore


def norm(comm, a, owned):
    """The 2-norm over all ranks of the first `owned` entries of `a` (ghosts not counted)."""
    a = a[:owned]
    return float(np.sqrt(comm.allreduce(float(a @ a))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("--scene", default="plane_strain_gradient")
    ap.add_argument("--t", type=float, nargs="+", default=[0.0, 0.5, 0.8, 0.9, 0.95, 0.99])
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    specimen, dt = restore(args.scene, args.checkpoint, comm)
    problem = specimen.problem
    say = print if comm.rank == 0 else (lambda *a, **k: None)

    def fields():
        return problem.u.x.array.copy(), problem.field.function.x.array.copy()

    first = problem.solve(dt)
    u_sol, e_sol = fields()
    du = u_sol - problem.committed_displacement
    problem.reject()
    problem.predict(dt)
    u_pred, e_pred = fields()
    problem.reject()
    index_map = problem.V.dofmap.index_map
    owned = index_map.size_local * problem.V.dofmap.index_map_bs
    error = norm(comm, u_sol - u_pred, owned) / norm(comm, du, owned)
    say(f"predictor error |u_sol - u_pred| / |du| = {error:.3g}")
    say(f"scene's predictor: {first.iterations} iterations, residuals "
        + " ".join(f"{r:.2g}" for r in first.residual_norms))
    extrapolate = problem._extrapolate     # the predictor's own step, then moved towards u_sol
    for t in args.t:
        def start(s, t=t):
            extrapolate(s)
            problem.u.x.array[:] = u_pred + t * (u_sol - u_pred)
            problem.field.function.x.array[:] = e_pred + t * (e_sol - e_pred)
        problem._extrapolate = start
        result = problem.solve(dt)
        say(f"t = {t:4.2f}: {result.iterations} iterations, residuals "
            + " ".join(f"{r:.2g}" for r in result.residual_norms))
        problem.reject()


if __name__ == "__main__":
    main()
