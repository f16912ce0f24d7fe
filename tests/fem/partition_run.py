"""Run under mpirun by test_partition.py: the 4 mm plane-strain sample mesh on N ranks.

    mpirun -n N python3 tests/fem/partition_run.py OUT.json

Rank 0 writes, per rank, its owned cells' midpoints (rounded to 1 nm) and its ghost count."""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

import numpy as np  # noqa: E402
from dolfinx.mesh import compute_midpoints  # noqa: E402

from fenics_granular.fem.mesh import rectangle_sample  # noqa: E402


def main(out):
    mesh = rectangle_sample(0.08, 0.14, 0.004).mesh
    cells = mesh.topology.index_map(2)
    mid = compute_midpoints(mesh, 2, np.arange(cells.size_local, dtype=np.int32))[:, :2]
    mine = {"midpoints": np.round(mid, 9).tolist(), "ghosts": int(cells.num_ghosts)}
    everyone = mesh.comm.gather(mine, root=0)
    if mesh.comm.rank == 0:
        Path(out).write_text(json.dumps(everyone))


if __name__ == "__main__":
    main(sys.argv[1])
