"""Studies: mesh refinement, error against run time, stability on stiff and extreme cases.

Each writes DIR/<study>.csv, DIR/<study>.md and PNGs; see README "Studies".
"""
import importlib
from pathlib import Path

STUDIES = {"refinement": "refinement", "cost": "cost", "stability": "stability"}


def add_arguments(p):
    p.add_argument("study", choices=sorted(STUDIES))
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--quick", action="store_true", help="fewer/smaller cases (a smoke run)")
    p.add_argument("--all-fine", action="store_true",
                   help="refinement: run the finest mesh (1 mm) for all three models, not only rate-dependent")
    p.add_argument("--np", type=int, default=1, dest="ranks",
                   help="MPI ranks for the finite-element runs of a study (mpirun subprocesses)")


def run(args):
    module = importlib.import_module(f"{__name__}.{STUDIES[args.study]}")
    args.out.mkdir(parents=True, exist_ok=True)
    return module.run(args)
