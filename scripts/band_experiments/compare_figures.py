"""Figs 15-17 of several finished plane-strain runs side by side (e.g. the local law beside
the gradient law): σ1/σ3 curves on one plot, εs and q at the end on one colour scale each.

    PYTHONPATH=. python3 scripts/band_experiments/compare_figures.py --out DIR \\
        "local, 1 mm=RUN_DIR" "gradient, 1 mm=RUN_DIR" ...

Writes DIR/fig15_compare.png (all runs), DIR/fig16_compare.png and DIR/fig17_compare.png (the
runs given with --maps, default all) from each run's history.csv and contours.npz; with
--log-eps Fig 16 shows log10 εs (floor 1e-4), so that a band of εs ~ 0.3 and one of ~ 5 both
show on the one colour scale.
"""
import argparse
from pathlib import Path

import numpy as np

from fenics_granular.scenes.plane_strain.figures import fig15, models_side_by_side


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    p.add_argument("--maps", nargs="*", help="labels of the runs whose maps are drawn")
    p.add_argument("--log-eps", action="store_true", help="Fig 16 in log10 εs")
    a = p.parse_args()
    runs = [r.rsplit("=", 1) for r in a.runs]
    a.out.mkdir(parents=True, exist_ok=True)
    fig15([(label, Path(d) / "history.csv") for label, d in runs], a.out / "fig15_compare.png")
    maps = [(label, d) for label, d in runs if a.maps is None or label in a.maps]
    eps, q = [], []
    for label, d in maps:
        with np.load(Path(d) / "contours.npz") as c:
            e = np.log10(np.maximum(c["eps_s"], 1e-4)) if a.log_eps else c["eps_s"]
            eps.append((label, c["polygons"], e))
            q.append((label, c["polygons"], c["q"] / 1e3))
    models_side_by_side(eps, a.out / "fig16_compare.png",
                        r"$\log_{10}\,\epsilon_s$" if a.log_eps else r"$\epsilon_s$",
                        "Fig 16: plastic shear strain at the end")
    models_side_by_side(q, a.out / "fig17_compare.png", "q [kPa]",
                        "Fig 17: deviatoric stress q at the end")


if __name__ == "__main__":
    main()
