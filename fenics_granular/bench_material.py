"""Throughput of the vectorised return map + consistent tangent, every point on the cone."""
from __future__ import annotations

import time

import numpy as np

from .material import CONE, GranularLaw, LawState, Material, PeakDilatancy, return_map


def cone_points(n, ncomp, seed=0):
    """Confined points whose random deviatoric strain increment puts every one on the cone."""
    rng = np.random.default_rng(seed)
    stress = np.r_[[-1e5] * 3, [0.0] * (ncomp - 3)]
    state = LawState.initial(n, ncomp, GranularLaw.history, stress=stress)
    state.eps_s[:] = rng.uniform(0.0, 0.1, n)
    state.rate[:] = rng.uniform(0.0, 1.0, n)
    strain = rng.normal(0.0, 1e-2, (n, ncomp))
    strain[:, :3] -= strain[:, :3].mean(axis=1, keepdims=True)
    strain *= 1e-2 / np.linalg.norm(strain, axis=1, keepdims=True)
    return state, strain


def material_throughput(sizes=(10**4, 10**5, 10**6), ncomps=(6, 4), repeats=3):
    mat = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                   dilatancy=PeakDilatancy(0.27, 0.02))
    rows = []
    for ncomp in ncomps:
        for n in sizes:
            state, strain = cone_points(n, ncomp)
            best, cpu, upd = np.inf, np.inf, None
            for _ in range(repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                upd = return_map(mat.law, state, strain, 0.01, out=upd)
                upd.tangent  # built lazily: force it inside the timing
                best = min(best, time.perf_counter() - t0)
                cpu = min(cpu, time.process_time() - c0)
            assert (upd.regime == CONE).all() and upd.ok
            rows.append({"ncomp": ncomp, "points": n, "seconds": best, "points_per_s": n / best,
                         "cpu_seconds": cpu, "local_iterations_max": int(upd.iterations.max())})
    return rows


def run(args):
    from .tables import markdown
    print("return map + consistent tangent, all points on the cone, one core, best of 3 "
          "(seconds: wall clock; cpu_seconds: this process's CPU time, which other jobs on "
          "shared cores inflate less)")
    print(markdown(material_throughput(),
                   ["ncomp", "points", "seconds", "points_per_s", "cpu_seconds",
                    "local_iterations_max"]))
