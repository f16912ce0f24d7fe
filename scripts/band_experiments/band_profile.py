"""The final band's angle along its length, from a plane-strain run's contours.npz.

The in-band cells at the end (`analysis.band.in_band`) are cut into shells by their distance
from the nucleus (the corner disc at the origin by default); each shell's cells get a weighted,
Tukey-refined line (as the segment fit does), and the band's exit on the far side x = W is the
rate-weighted mean height of its in-band cells there, giving the chord from the nucleus.

    PYTHONPATH=. python3 scripts/band_experiments/band_profile.py RUN_DIR [RUN_DIR ...]
"""
import sys
from pathlib import Path

import numpy as np

from fenics_granular.analysis.band import in_band, line_fit, polygon_areas

SHELLS = ((0.01, 0.05), (0.05, 0.09), (0.09, 0.125), (0.125, 0.17))     # m from the nucleus
TUKEY = 0.005                                                          # m


def profile(run_dir, nucleus=(0.0, 0.0), width=0.08):
    """([(shell, acute angle [deg])], exit height [m] on x = width, chord angle [deg])."""
    z = np.load(Path(run_dir) / "contours.npz")
    p = z["polygons"]
    xy = p.mean(axis=1)
    area = polygon_areas(p)
    band, w = in_band(z["rate"], area), area * z["rate"]
    r = np.hypot(*(xy - nucleus).T)
    angles = []
    for lo, hi in SHELLS:
        sel = band & (r > lo) & (r < hi)
        if sel.sum() >= 5:
            _, incl, _ = line_fit(xy[sel], w[sel], TUKEY)
            angles.append(((lo, hi), min(incl, 180.0 - incl)))
    edge = band & (xy[:, 0] > width - 0.03 * width)
    exit_y = float(np.sum(w[edge] * xy[edge, 1]) / np.sum(w[edge])) if edge.any() else float("nan")
    chord = float(np.degrees(np.arctan2(exit_y - nucleus[1], width - nucleus[0])))
    return angles, exit_y, chord


if __name__ == "__main__":
    for run in sys.argv[1:]:
        angles, exit_y, chord = profile(run)
        shells = "  ".join(f"{1e3 * lo:.0f}-{1e3 * hi:.0f} mm {a:.1f}°" for (lo, hi), a in angles)
        print(f"{run}: {shells}  | exit y {1e3 * exit_y:.0f} mm, chord {chord:.1f}°")
