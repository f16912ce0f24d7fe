"""Run under mpirun by test_parallel.py: layout checks and a short compression with a weak zone.

    mpirun -n N python3 tests/fem/parallel_checks.py OUT.json

Rank 0 writes the reaction history and the final cell averages, keyed by cell midpoint, so
runs on different rank counts can be compared."""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import numpy as np  # noqa: E402
import ufl  # noqa: E402
from dolfinx.mesh import compute_midpoints  # noqa: E402

from compression import build, run, sand  # noqa: E402
from layout import check_layout  # noqa: E402


def main(out):
    mat = sand("rate-dependent")
    # a body force (gravity of a 2000 kg/m³ sand) puts load on every ghost dof of the partition
    sample, problem, platens = build(mat, h=10e-3, weak=0.8, body_force=ufl.as_vector((0.0, -2000.0 * 9.81)))
    mesh, comm = sample.mesh, sample.mesh.comm
    check_layout(mesh)
    reactions, iterations, predictors = [], [], []

    def record(k, res):
        reactions.append(problem.reaction(platens.top_facets, 1))
        iterations.append(res.iterations)
        predictors.append(res.predictor)

    run(sample, problem, platens, 0.02, 10, record)
    # the loads' data is assembled again at every solve: twice must give the same vector
    repeat = [problem.loads.now()[1].norm() for _ in range(3)]
    rule = problem.rule
    fields = problem.point_fields()
    mid = compute_midpoints(mesh, 2, rule.cells)[:, :2]
    cells = np.column_stack([mid] + [rule.cell_average(fields[k]) for k in ("p", "q", "eps_s", "mu_bar")])
    cells = comm.gather(cells, root=0)
    if comm.rank == 0:
        cells = np.concatenate(cells)
        order = np.lexsort((np.round(cells[:, 1], 9), np.round(cells[:, 0], 9)))
        Path(out).write_text(json.dumps({
            "ranks": comm.size, "reactions": reactions, "iterations": iterations, "predictors": predictors, "load_norms": repeat,
            "cells": cells[order].tolist(),
            "plastic_fraction": float(np.mean(cells[:, 4] > 0)),
        }))


if __name__ == "__main__":
    main(sys.argv[1])
