"""Automatic shear-band detection from cell fields (pure numpy; MPI only through a passed comm).

Input: cell centroids (N, 2) [m], cell areas (N,) [m²] and cell averages of the plastic shear
strain rate ε̇s [1/s] (or of the increment of εs over the last steps — any field that is large
where the material is shearing now).

In-band criterion (documented, one knob): a cell is in the band when its rate exceeds
``k`` times the area-weighted mean rate of the whole sample (default k = 2).  Before
localization the rate is nearly uniform and few or no cells pass; once a band carries the
deformation and the rest unloads, the band passes as long as it covers less than 1/k of the
area.  The mean, not the median, is the reference because after localization most cells unload
elastically (rate exactly 0), which would make a median threshold zero.

Angles follow `analysis.acoustic`: inclinations in degrees from the horizontal in [0, 180),
counter-clockwise; ``acute`` = min(a, 180 − a).

With smooth platens the band reflects at the platens into several straight segments (a chevron
or a closed diamond).  `fit_segments` peels them off one at a time: a weighted Hough vote over
(normal angle, offset) picks the strongest line, its strip of cells is refined by weighted
principal axes (total least squares), removed, and the search repeats on the rest.  The dominant
segment is the one with the largest weight (area × rate).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import require

TUKEY_CELLS = 2.0      # Tukey biweight cut-off of the segment fit, in cell sizes


def gather_cells(comm, centroids, *fields):
    """All-gather owned-cell arrays onto every rank and sort them by centroid (x, then y).

    The sort makes every later reduction independent of the partition and rank count.
    `comm` is an mpi4py communicator or None (serial)."""
    arrays = [np.asarray(centroids, dtype=float)] + [np.asarray(f, dtype=float) for f in fields]
    if comm is not None and comm.size > 1:
        arrays = [np.concatenate(comm.allgather(a), axis=0) for a in arrays]
    xy = arrays[0]
    key = np.round(xy / 1e-9)                 # centroids differ by round-off between partitions
    order = np.lexsort((key[:, 1], key[:, 0]))
    return [a[order] for a in arrays]


def weighted_mean(values, weights):
    w = np.asarray(weights, dtype=float)
    return float(np.sum(w * values) / np.sum(w)) if np.sum(w) > 0 else float("nan")


def polygon_areas(polygons):
    """Areas [m²] of cells given as vertex loops (N, nv, 2) [m] (the shoelace formula)."""
    p = np.asarray(polygons, dtype=float)
    x, y = p[..., 0], p[..., 1]
    return 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))


def in_band(rate, area, k=2.0):
    """Boolean mask of in-band cells: rate > k × area-weighted mean rate (see module doc)."""
    require("band k", k, k > 1.0, "> 1")
    rate = np.asarray(rate, dtype=float)
    mean = weighted_mean(rate, area)
    if not mean > 0.0:
        return np.zeros(rate.shape, dtype=bool)
    return rate > k * mean


@dataclass
class Segment:
    """One straight band segment: inclination from the horizontal [deg], centre [m],
    length and width [m], and its share of the in-band weight."""

    inclination_deg: float
    acute_deg: float
    center: tuple
    length: float
    width: float
    weight_fraction: float
    cells: int


def _principal_axis(xy, w):
    """Weighted centroid, inclination [deg, 0–180) of the major axis and the spread across it."""
    c = np.sum(w[:, None] * xy, axis=0) / np.sum(w)
    d = xy - c
    cov = (w[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0) / np.sum(w)
    vals, vecs = np.linalg.eigh(cov)
    t = vecs[:, 1]
    angle = float(np.mod(np.degrees(np.arctan2(t[1], t[0])), 180.0))
    return c, angle, float(np.sqrt(max(vals[0], 0.0)))


def _hough_peak(xy, w, bin_width, angle_res_deg):
    """(normal angle [deg], offset [m]) of the heaviest strip of width 2·bin_width."""
    phi = np.radians(np.arange(0.0, 180.0, angle_res_deg))
    rho = xy @ np.stack([np.cos(phi), np.sin(phi)])                  # (n, M)
    lo = rho.min()
    idx = np.floor((rho - lo) / bin_width).astype(np.int64)
    nb = int(idx.max()) + 2
    acc = np.zeros((len(phi), nb))
    for m in range(len(phi)):
        acc[m] = np.bincount(idx[:, m], weights=w, minlength=nb)
    acc = acc[:, :-1] + acc[:, 1:]                                    # strips of two bins
    m, b = np.unravel_index(np.argmax(acc), acc.shape)
    return float(np.degrees(phi[m])), lo + (b + 1) * bin_width


def _along(xy, center, inclination_deg):
    t = np.radians(inclination_deg)
    return (xy - center) @ np.array([np.cos(t), np.sin(t)])


def _robust_line(xy, w, center, incl, scale, iterations):
    """Weighted total least squares with Tukey biweights on the distance to the line (weight 0
    beyond `scale` [m]), so cells of a reflected or crossing band near the segment do not pull
    it.  Returns (centre, inclination, spread across the ridge)."""
    spread = scale / 2.0
    for _ in range(iterations):
        t = np.radians(incl)
        u = ((xy - center) @ np.array([-np.sin(t), np.cos(t)])) / scale
        tw = w * np.clip(1.0 - u * u, 0.0, None) ** 2
        keep = tw > 0
        if keep.sum() < 3:
            break
        center, incl, spread = _principal_axis(xy[keep], tw[keep])
    return center, incl, spread


def line_fit(xy, w, scale, iterations=10):
    """(centre [m], inclination [deg, 0–180), spread [m]) of the line through the points xy
    (N, 2) [m] with weights w: weighted principal axes, then `iterations` Tukey-weighted
    refinements that drop points beyond `scale` [m] of the line (for a diffuse ridge, or one
    stretch of a band, where no Hough peak is needed to start from)."""
    center, incl, _ = _principal_axis(xy, w)
    return _robust_line(xy, w, center, incl, scale, iterations)


def _adapt(xy, w, center, incl, half, scale, cell_size, refine, rounds=12, tol=0.02):
    """Widen the Tukey cut-off to twice the strip half-width and refit until the half-width
    settles (within `tol`): a cut-off below the band's half-width sees a half-width of about
    the cut-off, so it doubles each round until it has the whole band, then stays."""
    for _ in range(rounds):
        scale = max(scale, 2.0 * half)
        center, incl, spread = _robust_line(xy, w, center, incl, scale, refine)
        new = max(1.5 * np.sqrt(3.0) * spread, cell_size)
        if abs(new - half) <= tol * half:
            return center, incl, new, scale
        half = new
    return center, incl, half, scale


def _strip(xy, center, inclination_deg, half_width):
    t = np.radians(inclination_deg)
    normal = np.array([-np.sin(t), np.cos(t)])
    return np.abs((xy - center) @ normal) <= half_width


def fit_segments(xy, area, weight, cell_size, max_segments=6, min_fraction=0.05,
                 angle_res_deg=0.5, refine=10, trim=0.2, adaptive=False):
    """Fit straight segments to in-band cells (centroids `xy`, `area`, `weight` = area × rate).

    `cell_size` [m] sets the Hough bin (two cells) and the smallest strip half-width; the final
    angle is fitted with a fraction `trim` of the segment length cut from each end.  The robust
    fit ignores cells beyond TUKEY_CELLS cells of the line, which suits a band one or two cells
    wide (the local law's) and caps the width it can see at ~4 cells; `adaptive` lets the
    cut-off follow the band's own half-width instead (`_adapt`), for a band many cells wide (a
    regularised law's), so that its width does not depend on the cell size.
    Stops when the remaining weight falls below `min_fraction` of the total or after
    `max_segments`.  Returns segments sorted by weight, dominant first."""
    xy = np.asarray(xy, dtype=float)
    weight = np.asarray(weight, dtype=float)
    area = np.asarray(area, dtype=float)
    total = weight.sum()
    left = np.ones(len(xy), dtype=bool)
    segments = []
    while total > 0 and len(segments) < max_segments and weight[left].sum() > min_fraction * total:
        sub = np.flatnonzero(left)
        phi, rho = _hough_peak(xy[sub], weight[sub], 2.0 * cell_size, angle_res_deg)
        incl = np.mod(phi + 90.0, 180.0)
        normal = np.array([np.cos(np.radians(phi)), np.sin(np.radians(phi))])
        center = rho * normal
        # band half-width from the Hough strip (uniform band: √3 × the spread), then a robust
        # fit that ignores cells beyond twice that distance
        scale = TUKEY_CELLS * cell_size
        center, incl, spread = _robust_line(xy[sub], weight[sub], center, incl, scale, refine)
        half = max(1.5 * np.sqrt(3.0) * spread, cell_size)
        if adaptive:
            center, incl, half, scale = _adapt(xy[sub], weight[sub], center, incl, half, scale,
                                               cell_size, refine)
        pick = sub[_strip(xy[sub], center, incl, half)]
        if len(pick) < 3:
            break
        along = _along(xy[pick], center, incl)
        # final fit without the segment ends, where it meets its reflection or a crossing band
        lo, hi = np.percentile(along, [100 * trim, 100 * (1 - trim)])
        core = pick[(along >= lo) & (along <= hi)]
        if len(core) >= 3:
            center, incl, _ = _robust_line(xy[core], weight[core], center, incl, scale, refine)
        along = _along(xy[pick], center, incl)
        length = float(np.ptp(along)) + cell_size
        segments.append(Segment(incl, float(min(incl, 180.0 - incl)),
                                tuple(float(c) for c in center), length,
                                float(area[pick].sum() / length),
                                float(weight[pick].sum() / total), int(len(pick))))
        left[pick] = False
    segments.sort(key=lambda s: -s.weight_fraction)
    return segments


@dataclass
class BandReport:
    """Band state of one step; averages are area-weighted, NaN where the set is empty."""

    band_fraction: float
    mu_bar_in_band: float
    mu_bar_out_band: float
    beta_in_band: float
    beta_out_band: float
    rate_in_band: float
    rate_out_band: float
    segments: list = field(default_factory=list)

    @property
    def dominant(self):
        return self.segments[0] if self.segments else None


def analyse(xy, area, rate, mu_bar, beta, cell_size, k=2.0, fit=True, **fit_options):
    """In/out-of-band averages of μ̄ and β, band fraction and (optionally) fitted segments."""
    mask = in_band(rate, area, k)
    out = ~mask

    def avg(values, m):
        return weighted_mean(values[m], area[m]) if m.any() else float("nan")

    segments = []
    if fit and mask.sum() >= 3:
        segments = fit_segments(xy[mask], area[mask], area[mask] * rate[mask], cell_size,
                                **fit_options)
    return BandReport(float(area[mask].sum() / area.sum()), avg(mu_bar, mask), avg(mu_bar, out),
                      avg(beta, mask), avg(beta, out), avg(rate, mask), avg(rate, out), segments)
