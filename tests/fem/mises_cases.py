"""A second law through `PlasticityProblem`: von Mises with linear hardening (material.mises).

    [mpirun -n N] python3 tests/fem/mises_cases.py OUT.json

Two problems with closed forms, written on the plugin API alone:
- shear: a square sheared homogeneously (u = (γ y, 0) on the whole boundary); τ(γ) elastic up
  to σy/√3, then τ = [σy + 3GH/(3G + H)(γ/√3 − σy/3G)]/√3 (fixed flow direction);
- cavity: the thick cylinder, perfectly plastic (H = 0), plane strain: once the wall is
  plastic σθ − σr = 2σy/√3, so p_a − p_b = (2/√3) σy ln(b/a).
"""
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parents[1])]

import numpy as np  # noqa: E402

E, NU, SY, H = 10e6, 0.3, 100e3, 1e6


def shear(n_steps=12, gamma_end=0.05):
    import dolfinx.fem
    import dolfinx.mesh
    from mpi4py import MPI

    from fenics_granular.fem import PlasticityProblem, displacement_space
    from fenics_granular.material.mises import MisesLaw

    mesh = dolfinx.mesh.create_unit_square(MPI.COMM_WORLD, 4, 4)
    V = displacement_space(mesh)
    law = MisesLaw(E, NU, SY, H)
    g = dolfinx.fem.Function(V)
    mesh.topology.create_connectivity(1, 2)
    facets = dolfinx.mesh.exterior_facet_indices(mesh.topology)
    bc = dolfinx.fem.dirichletbc(g, dolfinx.fem.locate_dofs_topological(V, 1, facets))
    problem = PlasticityProblem(V, law, [bc])
    taus = []
    for k in range(1, n_steps + 1):
        gamma = gamma_end * k / n_steps
        g.interpolate(lambda x: np.vstack([gamma * x[1], 0.0 * x[0]]))
        res = problem.solve(1.0)
        assert res.converged, res.reason_name
        problem.commit()
        taus.append(problem.rule.integrate(problem.state.stress[:, 3] / math.sqrt(2.0)))
    G = law.G
    gammas = gamma_end * np.arange(1, n_steps + 1) / n_steps
    q = np.where(gammas / math.sqrt(3) <= SY / (3 * G), 3 * G * gammas / math.sqrt(3),
                 SY + 3 * G * H / (3 * G + H) * (gammas / math.sqrt(3) - SY / (3 * G)))
    return {"tau": taus, "closed": (q / math.sqrt(3)).tolist(), "plastic": float(problem.committed.plastic.mean())}


def cavity():
    from fenics_granular.material.mises import MisesLaw
    from fenics_granular.studies import limit_loads as ll

    p_b, a, b = 100e3, 0.05, 0.1
    closed = 1.0 + 2.0 / math.sqrt(3.0) * SY / p_b * math.log(b / a)
    out = ll.cavity(h=10e-3, a=a, b=b, p_b=p_b, steps=20, law=MisesLaw(E, NU, SY, 0.0), closed=closed)
    out.pop("history")
    return out


if __name__ == "__main__":
    from mpi4py import MPI

    result = {"ranks": MPI.COMM_WORLD.size, "shear": shear(), "cavity": cavity()}
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps(result))
