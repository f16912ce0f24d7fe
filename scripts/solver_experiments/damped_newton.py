"""Newton with full steps that backtracks only where a step overshoots (README "Benchmarks").

A step is halved (up to four times) when the residual rises and is above GROW x the force scale,
or rises at iteration >= LATE.  GROW = 1e9, LATE = 99 is plain Newton (it follows SNES's
history).  Prints the backtracks and residual evaluations at the end.  An experiment, not part
of the plugin: it replaces a private method of `PlasticityProblem`.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/damped_newton.py MESH_MM OUT_DIR GROW LATE [MODEL]
"""
import sys

import numpy as np
from petsc4py import PETSc

from tries import R, run_with, stop_reason

GROW, LATE, HALVINGS = float(sys.argv[3]), int(sys.argv[4]), 4
STATS = {"backtracks": 0, "evals": 0}


def iterate(self):
    x, dx = self._x, self._x.duplicate()
    ksp, max_it = self.linear_solver, int(self.options.get("snes_max_it", 25))
    prev = None
    try:
        for it in range(max_it + 1):
            norm = self.residual(x).norm()
            STATS["evals"] += 1
            lam = 1.0
            while (it > 0 and np.isfinite(norm) and norm > prev and
                   (norm > GROW * self.force_scale or it >= LATE) and lam > 0.5 ** HALVINGS):
                lam *= 0.5
                x.axpy(-lam, dx)          # back to x_prev + lam*dx
                norm = self.residual(x).norm()
                STATS["evals"] += 1
                STATS["backtracks"] += 1
            reason = stop_reason(self, it, norm, max_it)
            if reason is not None:
                return reason, it, it
            ksp.setOperators(self.jacobian(x))
            ksp.solve(self._b, dx)            # the residual at x, left there by residual()
            dx.scale(-1.0)
            x.axpy(1.0, dx)
            prev = norm
    except PETSc.Error:
        return R.DIVERGED_LINEAR_SOLVE, len(self._norms), 0
    finally:
        dx.destroy()


run_with(iterate, sys.argv[1], sys.argv[2], sys.argv[5] if len(sys.argv) > 5 else None, (STATS,))
