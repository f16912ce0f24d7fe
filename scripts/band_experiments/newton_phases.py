"""Newton iterations per step by phase of finished plane-strain runs, from their history.csv.

The phases are those of the regularised headline (docs/internal_length.md, "Where the
iterations go"): before the acoustic onset (εa ≤ 2.7 %), to localization (≤ 3.8 %), the drop
(≤ 4.3 %) and the band carrying the load (to the end).  Also the run's steps, mean, maximum,
total iterations, cut-backs, peak and final σ1/σ3.

    PYTHONPATH=. python3 scripts/band_experiments/newton_phases.py RUN_DIR ...
"""
import sys
from pathlib import Path

from fenics_granular.tables import read_csv

PHASES = ((0.0, 2.7), (2.7, 3.8), (3.8, 4.3), (4.3, 100.0))     # εa [%]


def summary(run):
    """One line for the run in folder `run`."""
    h = read_csv(Path(run) / "history.csv")
    ea, its = 100 * h["axial_strain"][1:], h["newton_iterations"][1:]
    s13 = h["sigma1_sigma3"][1:]
    parts = []
    for a, b in PHASES:
        m = (ea > a + 1e-9) & (ea <= b + 1e-9)
        parts.append(f"{its[m].mean():.2f} ({m.sum()})" if m.any() else "-")
    return (f"{run}: {len(its)} steps, {its.mean():.3f} per step (max {its.max():.0f}), "
            f"{its.sum():.0f} in all, {h['cuts'][1:].sum():.0f} cut-backs; by phase "
            f"{' / '.join(parts)}; peak {s13.max():.4f}, end {s13[-1]:.4f}")


if __name__ == "__main__":
    for folder in sys.argv[1:]:
        print(summary(folder))
