"""Backward Euler, with an IMPL-EX step (`material.Implex`) where Newton fails instead of a
cut-back.

The question: IMPL-EX never fails but lags the band (README "IMPL-EX"); backward Euler is
exact but fails in the band phase.  Here a step whose backward-Euler Newton fails is solved
once more at the same dt with every zone's law in its IMPL-EX form; its converged strain is
then taken with the backward-Euler state at that strain (the residual left is the gap between
the explicit and the implicit stress, which the next step's Newton removes).  Steps under an
`IndirectControl` keep the plugin's path.  The other arguments go to `plane-strain`, e.g.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/implex_fallback.py --mesh-size 2 \\
        --out OUT_DIR --quiet -- -snes_max_it 12

An experiment: it patches `PlasticityProblem.solve` and reaches into the problem's zones.
"""
import sys
from dataclasses import replace

import fenics_granular.fem.problem as P

from tries import implex_laws, run_scene_with_solve

STATS = {"fallbacks": 0, "fallback_iterations": 0, "fallback_failed": 0}
tried = P.PlasticityProblem.solve


def solve(self, dt, predictor="auto", control=None):
    r = tried(self, dt, predictor, control)
    if r.converged or control is not None:
        return r
    self.reject()
    with implex_laws(self):
        explicit = tried(self, dt, predictor)
    STATS["fallbacks"] += 1
    STATS["fallback_iterations"] += explicit.iterations
    if not explicit.converged:
        STATS["fallback_failed"] += 1
        return r
    self.trial = None                    # the implicit state at the converged strain
    self._constitutive(self._x)
    if self._failures:
        return r
    return replace(explicit, predictor="implex")


run_scene_with_solve(solve, STATS, sys.argv[1:])
