"""Newton whose step is shortened where it would send many Gauss points to the cone's apex.

At the onset of localization a full Newton step from a good extrapolation sends hundreds of
points to the apex (README "Why the band phase fails"): their stress vanishes and the next
residual is 10⁵–10⁸.  Here, before a step x + α dx is taken, the laws are evaluated there (no
assembly) and α is halved (up to HALVINGS times) while the apex points would grow by more than
LIMIT × all points.  LIMIT = 1e9 is plain Newton (it follows SNES's history).  Prints the tries,
halvings and law evaluations at the end.  An experiment, not part of the plugin: it replaces a
private method of `PlasticityProblem`.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/apex_limited.py MESH_MM OUT_DIR LIMIT [MODEL]
"""
import sys

import numpy as np
from petsc4py import PETSc

from fenics_granular.material.return_map import APEX
from tries import R, run_with, stop_reason

LIMIT, HALVINGS = float(sys.argv[3]), 4
STATS = {"halvings": 0, "law_evaluations": 0}


def apex_count(problem, x):
    problem._constitutive(x)
    STATS["law_evaluations"] += 1
    if problem.trial is None:
        return np.inf
    return problem.comm.allreduce(int(np.count_nonzero(problem.current.regime == APEX)))


def iterate(self):
    x, dx = self._x, self._x.duplicate()
    ksp, max_it = self.linear_solver, int(self.options.get("snes_max_it", 25))
    total = self.comm.allreduce(self.rule.size)
    try:
        for it in range(max_it + 1):
            reason = stop_reason(self, it, self.residual(x).norm(), max_it)
            if reason is not None:
                return reason, it, it
            now = int(self.comm.allreduce(int(np.count_nonzero(self.current.regime == APEX))))
            ksp.setOperators(self.jacobian(x))
            ksp.solve(self._b, dx)            # the residual at x, left there by residual()
            dx.scale(-1.0)
            lam = 1.0
            x.axpy(lam, dx)
            if LIMIT < 1e9:
                while apex_count(self, x) > now + LIMIT * total and lam > 0.5 ** HALVINGS:
                    x.axpy(-0.5 * lam, dx)
                    lam *= 0.5
                    STATS["halvings"] += 1
    except PETSc.Error:
        return R.DIVERGED_LINEAR_SOLVE, len(self._norms), 0
    finally:
        dx.destroy()


run_with(iterate, sys.argv[1], sys.argv[2], sys.argv[4] if len(sys.argv) > 4 else None, (STATS,))
