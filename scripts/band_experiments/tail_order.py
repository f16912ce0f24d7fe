"""The order of Newton's quadratic tail in finished plane-strain runs, from their newton.csv.

Per step: the order log(r3/r2)/log(r2/r1) of the last three iterates above a cut-off, then the
median over the steps.  Two cut-offs: 1e-9 of the step's first residual, and a multiple of the
run's round-off floor (the median last residual of its steps).  On fine meshes the floor grows
with the dofs and the first cut-off sits on it, so that triple ends in round-off and reads low.

    PYTHONPATH=. python3 scripts/band_experiments/tail_order.py RUN_DIR ...
"""
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from fenics_granular.tables import read_csv


def steps(run):
    """{step: residual norms of its iterations} from `run`/newton.csv."""
    table, out = read_csv(Path(run) / "newton.csv"), defaultdict(list)
    for step, norm in zip(table["step"], table["residual_norm"]):
        out[int(step)].append(float(norm))
    return [np.array(v) for v in out.values()]


def median_order(norms, cut):
    """Median over the steps of the order of the last three iterates above cut(step's norms)."""
    orders = []
    for v in norms:
        kept = v[v > cut(v)]
        if len(kept) >= 3 and kept[-1] < kept[-2] < kept[-3]:
            orders.append(np.log(kept[-1] / kept[-2]) / np.log(kept[-2] / kept[-3]))
    return float(np.median(orders)), len(orders)


def main():
    for run in sys.argv[1:]:
        norms = steps(run)
        floor = float(np.median([v[-1] for v in norms if len(v) > 1]))
        cuts = {"1e-9 r0": lambda v: 1e-9 * v[0], "30 floor": lambda v: 30 * floor,
                "100 floor": lambda v: 100 * floor}
        found = {name: median_order(norms, cut) for name, cut in cuts.items()}
        print(f"{run}: floor {floor:.1e}  " + "  ".join(
            f"{name}: {o:.2f} (n = {n})" for name, (o, n) in found.items()))


if __name__ == "__main__":
    main()
