"""Run under mpirun -n 2 by test_inputs.py: an initial stress that is bad on one rank only is
refused on every rank (no rank left waiting in a collective call).  Rank 0 prints one line per
case and rank: 'rank case refused: <message>'."""
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from fenics_granular.errors import ParameterError  # noqa: E402
from fenics_granular.fem import PlasticityProblem, displacement_space, lateral_pressure, platen_bcs  # noqa: E402
from fenics_granular.fem.mesh import rectangle_sample  # noqa: E402

from compression import SIGMA_A, SIGMA_R, sand  # noqa: E402

comm = MPI.COMM_WORLD
S0 = [SIGMA_R, SIGMA_A, SIGMA_R, 0.0]
CASES = {"tension": [1e4, 1e4, 1e4, 0.0], "nan": [np.nan] * 4, "shape": None}


def on_one_rank(case):
    """Rows of `case` on the last rank, the consolidated stress elsewhere."""
    def rows(x):
        if comm.rank != comm.size - 1:
            return np.tile(S0, (len(x), 1))
        return np.zeros(3) if CASES[case] is None else np.tile(CASES[case], (len(x), 1))
    return rows


sample = rectangle_sample(0.08, 0.14, h=20e-3, algorithm="delaunay")
V = displacement_space(sample.mesh)
platens = platen_bcs(V, sample)
_, tractions = lateral_pressure(sample, -SIGMA_R)
for case in CASES:
    try:
        PlasticityProblem(V, sand(), platens.bcs, tractions, initial_stress=on_one_rank(case))
        outcome = "accepted"
    except ParameterError as e:
        outcome = f"refused: {e}"
    lines = comm.gather(f"{comm.rank} {case} {outcome}")     # rank 0 prints: no interleaved lines
    if comm.rank == 0:
        print("\n".join(lines), flush=True)
