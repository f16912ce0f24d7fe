"""Run under mpirun by test_parallel.py: the IMPL-EX cylinder of the limit loads (β = 0.5,
varying increments, 5 mm), its load history and Newton counts to OUT.json (rank 0).

    mpirun -n N python3 tests/fem/implex_parallel.py OUT.json"""
import json
import sys
from pathlib import Path

sys.path[:0] = [str(Path(__file__).resolve().parents[2])]

from mpi4py import MPI  # noqa: E402

from fenics_granular.studies import limit_loads as ll  # noqa: E402

if __name__ == "__main__":
    r = ll.cavity(h=5e-3, E_over_p=1e3, kind="varying", scheme="implex", steps=20)
    if MPI.COMM_WORLD.rank == 0:
        Path(sys.argv[1]).write_text(json.dumps({"ranks": MPI.COMM_WORLD.size, "history": r["history"],
                                                 "failed": r["failed_steps"], "mean_iterations": r["mean_iterations"]}))
