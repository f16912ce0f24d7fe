"""Does the band width follow ℓ?  Widths of plane-strain runs at chosen frames, over the whole
sample and in a window x < X where the band is a single one, and their shear-rate maps.

The width is the scene's (`analysis.band.analyse`, adaptive fit: cells above twice the mean
rate, area over length of the dominant segment); in the window the mean is the window's.  A
band that branches (ℓ = 0.6 mm past εa ≈ 3.5 %, two parallel bands at x > 40 mm) makes the
whole-sample segment span both branches; the window measures the single band.

    PYTHONPATH=. python3 scripts/band_experiments/ell_pair.py --out FIG.png \\
        --run LABEL:RUN_DIR:H_MM:FRAME ... [--window-mm 40 50]
"""
import argparse
from pathlib import Path

import numpy as np

from fenics_granular import plots
from fenics_granular.analysis.band import analyse
from fenics_granular.scenes.plane_strain.frames import cell_areas, read_frames


def frame(run, index):
    """(cell areas, the frame's fields) of frame `index` of `run`."""
    return cell_areas(run), read_frames(run, ("rate", "mu_bar", "beta"))[index][1]


def width(area, f, h, mask):
    """(width [mm], acute angle [°]) of the dominant segment of the cells in `mask`."""
    seg = analyse(f["cell_xy"][mask], area[mask], f["rate"][mask], f["mu_bar"][mask],
                  f["beta"][mask], h, adaptive=True).dominant
    return (1e3 * seg.width, seg.acute_deg) if seg else (np.nan, np.nan)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--run", action="append", required=True, help="LABEL:DIR:H_MM:FRAME")
    ap.add_argument("--window-mm", type=float, nargs="+", default=[40.0, 50.0])
    args = ap.parse_args()
    plt = plots.pyplot()
    fig, axes = plt.subplots(1, len(args.run), figsize=(3.2 * len(args.run), 5.2))
    for ax, spec in zip(np.atleast_1d(axes), args.run):
        label, run, h, index = spec.split(":")
        area, f = frame(Path(run), int(index))
        xy = f["cell_xy"]
        cells = [("whole", np.ones(len(xy), bool))] + [
            (f"x < {w:g} mm", xy[:, 0] < 1e-3 * w) for w in args.window_mm]
        found = [(name, *width(area, f, 1e-3 * float(h), m)) for name, m in cells]
        print(label, " | ".join(f"{n}: {w:.2f} mm at {a:.1f}°" for n, w, a in found))
        im = ax.scatter(1e3 * xy[:, 0], 1e3 * xy[:, 1], c=f["rate"] / f["rate"].mean(),
                        s=0.25 * (float(h) / 0.5) ** 2, vmin=0.0, vmax=8.0, rasterized=True)
        ax.axvline(args.window_mm[0], color="w", lw=0.6, ls="--")
        ax.set(aspect="equal", xlabel="x [mm]")
        ax.set_title(f"{label.replace(', ', chr(10))}\n{found[1][0]}: {found[1][1]:.1f} mm",
                     fontsize=8)
    np.atleast_1d(axes)[0].set_ylabel("y [mm]")
    fig.colorbar(im, ax=axes, label="shear rate / its mean", shrink=0.8)
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
