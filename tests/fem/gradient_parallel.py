"""Run under mpirun by test_gradient_problem.py: the gradient law on the 80 × 140 mm sample with a
weak disc, past the band's onset, on N ranks.

    mpirun -n N python3 tests/fem/gradient_parallel.py OUT.json

Rank 0 writes the reaction history, the Newton counts and the final cell averages (εs, ε̄)
keyed by cell midpoint, so runs on different rank counts can be compared."""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import numpy as np  # noqa: E402
from dolfinx.mesh import compute_midpoints  # noqa: E402

from compression import build, run, sand  # noqa: E402
from fenics_granular.material.gradient import GradientLaw  # noqa: E402

LENGTH, G_MOD = 0.02, 8.0       # m, -: resolved by the 10 mm mesh


def gradient(mat):
    return GradientLaw(mat.law, LENGTH, G_MOD)


def main(out):
    sample, problem, platens = build(sand(), h=10e-3, weak=0.8, law_of=gradient)
    comm = sample.mesh.comm
    reactions, iterations = [], []

    def record(k, res):
        reactions.append(problem.reaction(platens.top_facets, 1))
        iterations.append(res.iterations)

    run(sample, problem, platens, 0.05, 25, record)
    rule, fields = problem.rule, problem.point_fields()
    mid = compute_midpoints(sample.mesh, 2, rule.cells)[:, :2]
    names = ("eps_s", "eps_s_nonlocal", "q")
    cells = np.column_stack([mid] + [rule.cell_average(fields[k]) for k in names])
    cells = comm.gather(cells, root=0)
    if comm.rank == 0:
        cells = np.concatenate(cells)
        order = np.lexsort((np.round(cells[:, 1], 9), np.round(cells[:, 0], 9)))
        Path(out).write_text(json.dumps({"ranks": comm.size, "reactions": reactions,
                                         "iterations": iterations, "cells": cells[order].tolist()}))


if __name__ == "__main__":
    main(sys.argv[1])
