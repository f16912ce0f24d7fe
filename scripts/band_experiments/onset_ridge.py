"""The nucleating band read on saved onset fields, over the scene's annulus and three shells.

Both readings of `analysis.nucleation` (principal axes and the ridge model: the summary's
band_angle_at_onset_deg and band_angle_at_onset_ridge_deg), each ray with its share, over the
annulus and three shells, next to the acoustic prediction at the onset step.  Input: the .npz
files of `onset_field.py`.  Findings in docs/known_limits.md.

    PYTHONPATH=. python3 scripts/band_experiments/onset_ridge.py /tmp/onset_rd2.npz ...
"""
import sys

import numpy as np

from fenics_granular.analysis.nucleation import incipient_rays, ridge_rays

SHELLS = ((0.009, 0.02), (0.015, 0.03), (0.02, 0.04))


def main(files):
    for fn in files:
        d = np.load(fn)
        args = (d["xy"], d["area"], d["rate"], d["nucleus"])
        h, rings = float(d["h"]), ((float(d["inner"]), float(d["outer"])),) + SHELLS
        print(f"{fn}: acoustic at onset {float(d['inclinations'][0]):.2f} deg")
        for a, b in rings:
            scene = incipient_rays(*args, a, b, h)
            ridge = ridge_rays(*args, a, b, h)
            print(f"  {1e3 * a:4.0f}-{1e3 * b:3.0f} mm  scene fit "
                  + " ".join(f"{x:.1f}" for x, _ in scene)
                  + "  ridge " + " ".join(f"{x:.1f} ({w:.2f})" for x, w in ridge))


if __name__ == "__main__":
    main(sys.argv[1:])
