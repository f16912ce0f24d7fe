"""Newton monitor of the default plane-strain scene (README "Why the band phase fails").

For every failed attempt and every step of 9 or more iterations: the residual norm of each
Newton iteration with the number of Gauss points on the cone and at the apex (this rank's).
An experiment, not part of the plugin: it wraps private methods of `PlasticityProblem`.

    PYTHONPATH=. python3 scripts/solver_experiments/newton_monitor.py MESH_MM OUT_DIR
"""
import sys

import numpy as np

import fenics_granular.fem.problem as P
from fenics_granular.cli import main
from fenics_granular.fem import constitutive
from fenics_granular.material.return_map import APEX, CONE

LOG = []
orig = constitutive.LawPoints.write_tangent


def write_tangent(self, trial, tangent, apex_stiffness):
    reg = np.concatenate([p.regime for p in trial.parts])
    LOG.append((int((reg == CONE).sum()), int((reg == APEX).sum())))
    return orig(self, trial, tangent, apex_stiffness)


constitutive.LawPoints.write_tangent = write_tangent

orig_solve = P.PlasticityProblem.solve


def solve(self, dt, *a, **k):
    LOG.clear()
    res = orig_solve(self, dt, *a, **k)
    norms = res.residual_norms
    if not res.converged or res.iterations >= 9:
        print(f"  {'FAIL' if not res.converged else 'hard'} dt={dt:.3g} {res.reason_name} f_ref={res.force_scale:.3g} "
              f"tol={self.tolerance:.3g}")
        for i, fn in enumerate(norms):
            c = LOG[i] if i < len(LOG) else ("", "")
            print(f"     it {i:2d} |r| {fn:10.3e} cone {c[0]} apex {c[1]}")
    return res


P.PlasticityProblem.solve = solve


main(["plane-strain", "--out", sys.argv[2], "--mesh-size", sys.argv[1]])
