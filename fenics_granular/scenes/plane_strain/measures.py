"""What is measured on the committed step of a `Specimen` (numpy; collective over its ranks).

Global measures: the axial stress σa is the top-platen reaction over the width; σr is the
applied lateral stress; σzz the sample average of the out-of-plane stress.  From these,
``sigma1_sigma3`` = σa/σr and ``stress_ratio`` = −q/p of the average stress (q = √(3 J2)).
Band measures: cell averages of the Gauss-point fields, the band report of `analysis.band`
and the loss of ellipticity of `analysis.acoustic`; each is identical on every rank.
"""
from __future__ import annotations

import numpy as np

from ...analysis import band as band_analysis, nucleation
from ...analysis.acoustic import localization
from ...material.return_map import CONE


class Measures:
    """The measures of one `Specimen` (see the module docstring)."""

    def __init__(self, specimen):
        self.specimen = specimen
        self.setup, self.comm = specimen.setup, specimen.comm

    def global_stress(self):
        """Sample-level stresses [Pa] and ratios (see module docstring)."""
        spec = self.specimen
        sa = spec.problem.reaction(spec.platens.top_facets, 1) / self.setup.width
        sr = self.setup.sigma_r
        szz = spec.rule.integrate(spec.problem.current.stress[:, 2]) / spec.area
        p = (sa + sr + szz) / 3.0
        q = np.sqrt(0.5 * ((sa - sr) ** 2 + (sr - szz) ** 2 + (szz - sa) ** 2))
        return {"axial_stress": sa, "lateral_stress": sr, "out_of_plane_stress": szz,
                "stress_ratio": -q / p, "sigma1_sigma3": sa / sr}

    def cell_fields(self):
        """Owned-cell averages of the committed point fields (n_cells,) each."""
        problem, rule = self.specimen.problem, self.specimen.rule
        fields = problem.point_fields(problem.current)
        return {k: rule.cell_average(v) for k, v in fields.items() if k != "regime"}

    def band(self, fields=None):
        """`analysis.band.BandReport` of the committed step, identical on every rank.  A
        gradient law's band is many cells wide: its segments are fitted with the cut-off
        following the band's own width (`fit_segments`' `adaptive`), the local law's as before."""
        f = fields or self.cell_fields()
        xy, area, rate, mu_bar, beta = band_analysis.gather_cells(
            self.comm, self.specimen.centroids, self.specimen.areas, f["rate"], f["mu_bar"],
            f["beta"])
        return band_analysis.analyse(xy, area, rate, mu_bar, beta, self.setup.h,
                                     k=self.setup.band["k"], adaptive=bool(self.setup.gradient))

    def incipient(self, fields, acoustic):
        """Both readings of `analysis.nucleation` over the `onset_annulus`, identical on every
        rank: {"incipient_rays": principal axes, "ridge_rays": the ridge model}."""
        xy, area, rate = band_analysis.gather_cells(self.comm, self.specimen.centroids,
                                                    self.specimen.areas, fields["rate"])
        args = (xy, area, rate, *self.onset_annulus(acoustic), self.setup.h)
        return {"incipient_rays": nucleation.incipient_rays(*args),
                "ridge_rays": nucleation.ridge_rays(*args)}

    def onset_annulus(self, acoustic):
        """(nucleus [m], r_inner, r_outer [m]) of the nucleating-band fit: the weak disc's centre
        (without a disc: the point of first loss of ellipticity of the `acoustic` dict), from one
        cell beyond the disc (at least 3 mm) to [band] onset_radius_mm, at least 8 cells."""
        s = self.setup
        nucleus = s.disc_center if s.weak is not None else acoustic["point_m"]
        inner = (s.disc_radius if s.weak is not None else 0.0) + max(s.h, 3e-3)
        outer = max(1e-3 * s.band["onset_radius_mm"], 8.0 * s.h, 2.0 * inner)
        return nucleus, inner, outer

    def in_out_means(self, fields, name):
        """Area-weighted means of cell field `name` inside and outside the band (`band_cells`)."""
        mask, a, f = self.band_cells(fields["rate"]), self.specimen.areas, fields[name]
        s = self.comm.allreduce(np.array([a[mask] @ f[mask], a[mask].sum(), a[~mask] @ f[~mask],
                                          a[~mask].sum()]))
        return s[0] / s[1] if s[1] > 0 else float("nan"), s[2] / s[3] if s[3] > 0 else float("nan")

    def band_cells(self, rate):
        """Local mask of the in-band owned cells (the criterion of `analysis.band.in_band`,
        with the area-weighted mean rate reduced over all ranks)."""
        total = self.comm.allreduce(float(np.dot(self.specimen.areas, rate)))
        return rate > self.setup.band["k"] * total / self.specimen.area

    def acoustic(self, cell_mask=None):
        """Loss of ellipticity over the cone Gauss points (same result on every rank), of the
        long-wave tangent (`MergedResponse.long_wave_tangent`: the law's own tangent for a local
        law; for a gradient law the local law's bifurcation from the same state), and for a
        gradient law also `short_wave_det_min`, the same minimum for the tangent at fixed ε̄:
        below 0 the gradient term no longer keeps the problem elliptic at short waves.

        det_min: min of det A / det A_elastic over all points, with the conjugate inclinations
        [deg from the horizontal] and position [m] of the minimising point (ties broken by
        position).  right_deg / left_deg: medians, over the cone points of the cells in
        `cell_mask` (the band), of the minimising conjugate leaning right (inclination < 90°)
        and left (> 90°) — the direction of det A's minimum does not depend on the hardening,
        so it is the Rudnicki–Rice angle of that material whether det has crossed 0 or not;
        n_points: how many band points entered."""
        rule, upd = self.specimen.rule, self.specimen.problem.current
        cone = np.flatnonzero(upd.regime == CONE)
        best = (np.inf, (np.nan, np.nan), (np.nan, np.nan))
        sel = np.zeros((0, 2))
        if len(cone):
            tangent = upd.long_wave_tangent[cone]
            loc = localization(tangent, scale=self.specimen.elastic_det)
            i = int(np.argmin(loc["det_min"]))
            # the conjugate pair ascending: which of the two is the lower minimum is round-off
            # when the state is symmetric
            best = (float(loc["det_min"][i]),
                    tuple(sorted(float(a) for a in loc["inclination_deg"][i])),
                    tuple(float(c) for c in rule.coordinates[cone[i]]))
            if cell_mask is not None:
                sel = loc["inclination_deg"][cell_mask[rule.point_cells[cone]]]
        det, incl, xy = min(self.comm.allgather(best), key=lambda b: (b[0], b[2]))
        sel = np.concatenate(self.comm.allgather(sel)).ravel()
        sel = sel[np.isfinite(sel)]
        right, left = sel[sel < 90.0], sel[sel >= 90.0]
        out = {"det_min": det, "inclinations_deg": incl, "point_m": xy,
               "n_points": int(len(sel) // 2),
               "right_deg": float(np.median(right)) if len(right) else None,
               "left_deg": float(np.median(left)) if len(left) else None}
        if upd.has_nonlocal:
            out["short_wave_det_min"] = self._short_wave_det(upd, cone)
        return out

    def _short_wave_det(self, upd, cone):
        """min det A / det A_elastic of the tangent at fixed ε̄ over the cone points (all ranks)."""
        det = np.inf
        if len(cone):
            loc = localization(upd.tangent[cone], scale=self.specimen.elastic_det)
            det = float(loc["det_min"].min())
        return min(self.comm.allgather(det))

    def measure_step(self):
        """(cell fields, band report, acoustic dict) of the committed step, the acoustic one over
        the band's cells."""
        fields = self.cell_fields()
        band = self.band(fields)
        return fields, band, self.acoustic(self.band_cells(fields["rate"]))
