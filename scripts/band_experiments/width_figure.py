"""Band width against the mesh size, local law beside the gradient law, on one log-log plot.

Each RUN_DIR is a finished plane-strain run (summary.json, frames); its band width is read
at the frame nearest to εa = --strain (default 4 %) as the scene measures it
(`studies.band_width.frame_widths`: the adaptive fit for a gradient run), with the run's mesh
size from its summary.  Prints the widths and the exponent of width against h per law.

    PYTHONPATH=. python3 scripts/band_experiments/width_figure.py --out FIG.png \\
        --local RUN_DIR ... --gradient RUN_DIR ... [--strain 0.04]
"""
import argparse
import json
from pathlib import Path

import numpy as np

from fenics_granular import plots
from fenics_granular.studies.band_width import frame_widths


def widths(dirs, strain):
    """[(h [mm], width [mm])] of the runs in `dirs`, sorted by h."""
    out = []
    for d in map(Path, dirs):
        s = json.loads((d / "summary.json").read_text())
        h = s["setup"]["mesh_size_m"]
        w = frame_widths(d, h, bool(s["setup"].get("gradient_length_m")), (strain,))
        out.append((1e3 * h, 1e3 * w.get(strain, np.nan)))
    return sorted(out)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--local", nargs="*", default=[])
    p.add_argument("--gradient", nargs="*", default=[])
    p.add_argument("--strain", type=float, default=0.04)
    a = p.parse_args()
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(5, 4))
    for k, (label, dirs) in enumerate((("local law", a.local), ("gradient law", a.gradient))):
        if not dirs:
            continue
        hw = np.array(widths(dirs, a.strain))
        slope = np.polyfit(np.log(hw[:, 0]), np.log(hw[:, 1]), 1)[0] if len(hw) > 1 else np.nan
        print(f"{label}: " + ", ".join(f"h {h:g} mm: {w:.2f} mm" for h, w in hw)
              + f"; width ~ h^{slope:.2f}")
        ax.loglog(hw[:, 0], hw[:, 1], "o-", c=f"C{k}", label=f"{label} (~h^{slope:.2f})")
    ax.set(xlabel="h [mm]", ylabel=f"band width at εa = {100 * a.strain:g} % [mm]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    plots.save(fig, a.out)


if __name__ == "__main__":
    main()
