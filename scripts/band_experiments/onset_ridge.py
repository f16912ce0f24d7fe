"""A second reading of the nucleating band: a ridge model fitted to the onset field, per shell.

The scene's `analysis.band.incipient_rays` reads the nucleating band from principal axes of the
excess shear rate around the weak disc.  This script fits instead, per quadrant around the
nucleus, f ≈ b0 + b1·φ + b2·r + A·exp(−d²/2s²) (d: distance to a ray from the nucleus), which is
unbiased on synthetic ridges cut by the sample's edges with a sloping background (within 0.5°,
where principal axes were off by up to 7°), and prints both readings over the annulus and over
three shells, next to the acoustic prediction at the onset step.  Input: the .npz files of
`onset_field.py`.  Findings in README "Band at onset" (known limits).

    PYTHONPATH=. python3 scripts/band_experiments/onset_ridge.py /tmp/onset_rd2.npz ...
"""
import sys

import numpy as np

from fenics_granular.analysis.band import incipient_rays

SHELLS = ((0.009, 0.02), (0.015, 0.03), (0.02, 0.04))


def ridge_rays(xy, area, rate, nucleus, r_inner, r_outer, cell_size):
    """[(acute inclination [deg], quadrant)] of the ridge fit, one per quadrant with >= 5 cells
    and a raised rate."""
    d = xy - np.asarray(nucleus)
    r = np.hypot(d[:, 0], d[:, 1])
    rays = []
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            sel = (r > r_inner) & (r < r_outer) & (sx * d[:, 0] > 0) & (sy * d[:, 1] > 0)
            if sel.sum() >= 5 and np.ptp(rate[sel]) > 0:
                rays.append((_ridge_inclination(d[sel] * [sx, sy], area[sel], rate[sel], cell_size, r_outer),
                             (int(sx), int(sy))))
    return rays


def _ridge_inclination(p, w, f, cell_size, r_outer, step_deg=0.25):
    """Inclination [deg, 0–90] of the ray from the origin, into the quadrant x, y > 0, that
    best fits f ≈ b0 + b1·φ + b2·r + A·exp(−d²/2s²) (weights w, A > 0): d the distance of the
    points p to the ray, (r, φ) their polar coordinates — the background is not flat near a
    platen or a free side, and a flat one tilts the ridge.  A grid over the angle and over s
    from half a cell to r_outer/4, the linear coefficients by weighted least squares in closed
    form (projection onto the complement of the background), then a parabola through the best
    angle and its neighbours."""
    angles = np.arange(step_deg, 90.0, step_deg)
    widths = cell_size * np.geomspace(0.5, max(0.25 * r_outer / cell_size, 1.0), 24)
    sw = np.sqrt(w / w.sum())
    background = np.stack([np.ones(len(p)), np.arctan2(p[:, 1], p[:, 0]), np.hypot(p[:, 0], p[:, 1]) / r_outer])
    q, _ = np.linalg.qr((background * sw).T)                       # orthonormal in the weighted product

    def residual(v):                                                # rows of v, background removed
        v = v * sw
        return v - (v @ q) @ q.T

    fr = residual(f)
    best = np.full(len(angles), np.inf)
    for i, t in enumerate(np.radians(angles)):
        along = p @ [np.cos(t), np.sin(t)]
        across = np.where(along > 0, np.abs(p @ [-np.sin(t), np.cos(t)]), np.hypot(p[:, 0], p[:, 1]))
        gr = residual(np.exp(-0.5 * (across[None, :] / widths[:, None]) ** 2))   # (widths, points)
        cov, var = gr @ fr, np.einsum("ij,ij->i", gr, gr)
        gain = np.where((cov > 0) & (var > 0), cov * cov / np.where(var > 0, var, 1.0), 0.0)
        best[i] = -gain.max()          # the SSE is |fr|² − cov²/var: minimise −cov²/var
    k = int(np.argmin(best))
    if 0 < k < len(angles) - 1:
        lo, mid, hi = best[k - 1:k + 2]
        curv = lo - 2 * mid + hi
        shift = 0.5 * (lo - hi) / curv if curv > 0 else 0.0
        return float(angles[k] + step_deg * np.clip(shift, -0.5, 0.5))
    return float(angles[k])


def main(files):
    for fn in files:
        d = np.load(fn)
        args = (d["xy"], d["area"], d["rate"], d["nucleus"])
        h, rings = float(d["h"]), ((float(d["inner"]), float(d["outer"])),) + SHELLS
        print(f"{fn}: acoustic at onset {float(d['inclinations'][0]):.2f} deg")
        for a, b in rings:
            scene = incipient_rays(*args, a, b, h)
            ridge = ridge_rays(*args, a, b, h)
            print(f"  {1e3 * a:4.0f}-{1e3 * b:3.0f} mm  scene fit " + " ".join(f"{x:.1f}" for x, _ in scene)
                  + "  ridge " + " ".join(f"{x:.1f}{q}" for x, q in ridge))


if __name__ == "__main__":
    main(sys.argv[1:])
