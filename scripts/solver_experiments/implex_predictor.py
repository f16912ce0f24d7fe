"""Backward Euler, with an IMPL-EX solve as the *initial guess* of a step whose Newton failed
(instead of a cut-back), the step then solved again by backward Euler from there.

Unlike `implex_fallback.py`, nothing of IMPL-EX is committed: a step is accepted only when the
backward-Euler Newton converges, so the curve is backward Euler's.  The question is whether
the IMPL-EX displacement (SPD Jacobian, no cone/apex switch inside the step) is a start from
which the implicit Newton passes the band phase that it fails from the extrapolation.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/implex_predictor.py --mesh-size 4 \\
        --out OUT_DIR --quiet

An experiment: it patches `PlasticityProblem.solve` and reaches into the problem's zones.
"""
import sys

import fenics_granular.fem.problem as P

from tries import implex_laws, run_scene_with_solve

STATS = {"rescues_tried": 0, "rescued": 0, "implex_failed": 0, "rescue_iterations": 0}
tried = P.PlasticityProblem.solve


def implex_guess(self, dt):
    """The IMPL-EX solution of this step (dof values), or None."""
    with implex_laws(self):
        explicit = tried(self, dt)
    STATS["rescue_iterations"] += explicit.iterations
    u = self.u.x.array.copy() if explicit.converged else None
    self.reject()
    return u


def solve(self, dt, predictor="auto", control=None):
    r = tried(self, dt, predictor, control)
    if r.converged or control is not None:
        return r
    self.reject()
    STATS["rescues_tried"] += 1
    u = implex_guess(self, dt)
    if u is None:
        STATS["implex_failed"] += 1
        return r
    own = self._predict

    def from_implex(mode, control, data):
        own("none", control, data)
        self.u.x.array[:] = u
        return "implex"

    self._predict = from_implex
    try:
        again = tried(self, dt)
    finally:
        del self._predict
    STATS["rescue_iterations"] += again.iterations
    if again.converged:
        STATS["rescued"] += 1
        return again
    return r


run_scene_with_solve(solve, STATS, sys.argv[1:])
