"""The band as it nucleates: rays of raised shear rate around an imperfection (pure numpy).

At the onset of localization the shear-strain rate is still diffuse, but it is already raised
along the rays the band will take from its nucleus; their angle is what the acoustic tensor
(Rudnicki–Rice) predicts.  The band that later carries the deformation can turn.  Each
quadrant around the nucleus is read separately over an annulus r_inner < r < r_outer, and a
ray is kept when its quadrant holds at least `min_share` of the annulus' excess rate
area × max(rate − mean, 0) (a quadrant outside the sample, or without a band, holds none).

Two readings, each [(acute inclination [deg], share)] sorted by share:

- `incipient_rays`: weighted principal axes of the excess, then a Tukey-weighted line;
- `ridge_rays`: a ridge profile over a sloping background, f ≈ b0 + b1·φ + b2·r + A·exp(−d²/2s²)
  (d the distance to a ray from the nucleus).  Principal axes lean towards wherever the
  background is higher (near a platen or a free side the diffuse rate is not flat) and towards
  the far end of a band that steepens; the ridge fit takes the background out and fits the
  ray itself (tests: within 0.4° on synthetic rays over sloping backgrounds, where the principal
  axes are off by up to 6°).

`incipient_angle` averages either list by share.
"""
from __future__ import annotations

import numpy as np

from .band import TUKEY_CELLS, line_fit, weighted_mean

ANGLE_STEP_DEG = 0.25        # grid of the ridge fit's angle, refined by a parabola


def _quadrants(xy, area, rate, nucleus, r_inner, r_outer, min_share):
    """Yield (mask of the quadrant's annulus cells, excess weights, share, (sx, sy)) for each
    quadrant around `nucleus` holding >= `min_share` of the annulus' excess and >= 5 cells."""
    d = xy - np.asarray(nucleus, dtype=float)
    r = np.hypot(d[:, 0], d[:, 1])
    excess = area * np.clip(rate - weighted_mean(rate, area), 0.0, None)
    ring = (r > r_inner) & (r < r_outer)
    total = excess[ring].sum()
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            sel = ring & (sx * d[:, 0] > 0) & (sy * d[:, 1] > 0)
            share = excess[sel].sum() / total if total > 0 else 0.0
            if share >= min_share and (sel & (excess > 0)).sum() >= 5:
                yield sel, excess, float(share), (sx, sy)


def _as_arrays(xy, area, rate):
    return (np.asarray(a, dtype=float) for a in (xy, area, rate))


def incipient_rays(xy, area, rate, nucleus, r_inner, r_outer, cell_size, min_share=0.1):
    """Principal-axis reading of the nucleating band (module docstring): per quadrant, weighted
    principal axes of the excess, then Tukey-weighted total least squares within r_outer/4 of
    the line (the precursor is diffuse, several cells wide).  xy [m], area [m²], rate [1/s],
    nucleus [m], radii [m], cell_size [m].  Returns [(acute_deg, share)], largest share first."""
    xy, area, rate = _as_arrays(xy, area, rate)
    rays = []
    for sel, excess, share, _ in _quadrants(xy, area, rate, nucleus, r_inner, r_outer, min_share):
        sel = sel & (excess > 0)
        _, incl, _ = line_fit(xy[sel], excess[sel], max(0.25 * r_outer, TUKEY_CELLS * cell_size))
        rays.append((float(min(incl, 180.0 - incl)), share))
    return sorted(rays, key=lambda ray: -ray[1])


def ridge_rays(xy, area, rate, nucleus, r_inner, r_outer, cell_size, min_share=0.1):
    """Ridge-fit reading of the nucleating band (module docstring), same arguments and return
    as `incipient_rays`; every cell of the quadrant's annulus enters the fit (the background is
    fitted, not thresholded away), weighted by its area."""
    xy, area, rate = _as_arrays(xy, area, rate)
    d = xy - np.asarray(nucleus, dtype=float)
    rays = []
    for sel, _, share, flip in _quadrants(xy, area, rate, nucleus, r_inner, r_outer, min_share):
        if np.ptp(rate[sel]) > 0:
            incl = _ridge_inclination(d[sel] * flip, area[sel], rate[sel], cell_size, r_outer)
            rays.append((incl, share))
    return sorted(rays, key=lambda ray: -ray[1])


def _ridge_inclination(p, w, f, cell_size, r_outer):
    """Inclination [deg, 0–90] of the ray from the origin into x, y > 0 that best fits
    f ≈ b0 + b1·φ + b2·r + A·exp(−d²/2s²) with A > 0 (weights w; (r, φ) polar coordinates of
    the points p [m], d their distance to the ray, or to the origin behind it).  A grid over the
    angle and over s from half a cell to r_outer/4; the linear coefficients in closed form (the
    background projected out in the weighted product, so the fit's gain is cov²/var); then a
    parabola through the best angle and its neighbours."""
    angles = np.arange(ANGLE_STEP_DEG, 90.0, ANGLE_STEP_DEG)
    widths = cell_size * np.geomspace(0.5, max(0.25 * r_outer / cell_size, 1.0), 24)
    sw = np.sqrt(w / w.sum())
    r = np.hypot(p[:, 0], p[:, 1])
    background = np.stack([np.ones(len(p)), np.arctan2(p[:, 1], p[:, 0]), r / r_outer])
    q, _ = np.linalg.qr((background * sw).T)

    def without_background(v):                     # rows of v
        v = v * sw
        return v - (v @ q) @ q.T

    fr = without_background(f)
    loss = np.empty(len(angles))
    for i, t in enumerate(np.radians(angles)):
        along = p @ [np.cos(t), np.sin(t)]
        across = np.where(along > 0, np.abs(p @ [-np.sin(t), np.cos(t)]), r)
        # (widths, points)
        g = without_background(np.exp(-0.5 * (across[None, :] / widths[:, None]) ** 2))
        cov, var = g @ fr, np.einsum("ij,ij->i", g, g)
        gain = np.where((cov > 0) & (var > 0), cov * cov / np.where(var > 0, var, 1.0), 0.0)
        loss[i] = -gain.max()                      # SSE = |fr|² − cov²/var
    k = int(np.argmin(loss))
    shift = 0.0
    if 0 < k < len(angles) - 1:
        lo, mid, hi = loss[k - 1:k + 2]
        curv = lo - 2 * mid + hi
        shift = float(np.clip(0.5 * (lo - hi) / curv, -0.5, 0.5)) if curv > 0 else 0.0
    return float(angles[k] + ANGLE_STEP_DEG * shift)


def incipient_angle(rays):
    """Share-weighted mean acute inclination [deg] of `incipient_rays` or `ridge_rays`, NaN
    without rays."""
    if not rays:
        return float("nan")
    a, w = np.array(rays).T
    return float(np.sum(a * w) / np.sum(w))
