"""Studies: mesh refinement, error against run time, stability on stiff and extreme cases, the
calibration of the plane-strain experiment and the mesh objectivity of its band.

Each writes DIR/<study>.csv, DIR/<study>.md and PNGs; see docs/studies.md.
"""
import importlib
from pathlib import Path

STUDIES = {"refinement": "refinement", "cost": "cost", "stability": "stability",
           "experiment": "experiment", "band-width": "band_width",
           "one-path": "one_path"}


def add_arguments(p):
    p.add_argument("study", choices=sorted(STUDIES))
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--quick", action="store_true", help="fewer/smaller cases (a smoke run)")
    p.add_argument("--all-fine", action="store_true",
                   help="refinement: run the finest mesh (1 mm) for all three models, not only "
                        "rate-dependent")
    p.add_argument("--np", type=int, default=1, dest="ranks",
                   help="MPI ranks for the finite-element runs of a study (mpirun subprocesses; "
                        "one-path: the pair's, default 2)")
    p.add_argument("--mesh-size", type=float, metavar="MM",
                   help="experiment: the fit's mesh (default 4); one-path: the runs' mesh "
                        "(default the scene's)")
    p.add_argument("--scene", metavar="SCENE",
                   help="band-width: the plane-strain scene (default plane_strain; e.g. "
                        "plane_strain_gradient); one-path: default plane_strain_gradient; cost: "
                        "the finite-element sweeps' scene (default plane_strain)")
    p.add_argument("--levels", type=lambda s: [float(v) for v in s.split(",")], metavar="MM,MM,...",
                   help="band-width: the meshes (default 4,2,1,0.5; finished runs are reused)")


def run(args):
    module = importlib.import_module(f"{__name__}.{STUDIES[args.study]}")
    args.out.mkdir(parents=True, exist_ok=True)
    return module.run(args)
