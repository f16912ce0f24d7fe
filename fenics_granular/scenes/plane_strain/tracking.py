"""What a plane-strain run tracks over its steps: acoustic onset, the nucleating band and the
measured localization (pure numpy; the tracker's dict goes into the checkpoint's JSON)."""
from __future__ import annotations

import numpy as np


class Tracker:
    """First acoustic loss of ellipticity and first measured localization (JSON-able).

    Measured localization: diffuse plastic flow has been established (mean shear rate outside
    the band >= 0.1 × the global axial rate at some step), and now the in-band mean rate is
    >= `localized_ratio` × the out-of-band one, with a dominant segment at least
    `min_length_fraction` × the sample width and 4 × its own width long.  The first condition
    skips the start of yielding, when only part of the sample flows; the last, a blob.
    Short-wave loss (gradient laws only): the first step where the tangent at fixed ε̄ has
    det A <= 0 at some point, i.e. where the gradient modulus g no longer keeps the problem
    elliptic (the band can then narrow with the mesh).
    Acoustic onset: the first step with det A <= 0 at some Gauss point (of the long-wave
    tangent: for a gradient law, the local law's bifurcation); the predicted angle is
    taken from the band's Gauss points at the first step from onset on that has band cells
    (`onset_band`), else at the point of minimal det A.  At that onset step the incipient band
    is measured too: the rays of raised shear rate around the imperfection (`incipient`, a
    callable returning both readings of `analysis.nucleation`), i.e. the band as it nucleates,
    which is what the acoustic tensor predicts; the band that later carries the deformation can turn
    (on the 80 mm wide sample it curves into the platens' diamond, see docs/plane_strain.md)."""

    def __init__(self, d=None):
        self.d = d or {"onset": None, "onset_band": None, "localization": None, "diffuse": False}

    def record_step(self, step, ea, acoustic, band, setup, incipient):
        if "short_wave_det_min" in acoustic:
            short = acoustic["short_wave_det_min"]
            if self.d.get("short_wave_loss") is None and short <= 0:
                self.d["short_wave_loss"] = {"step": step, "axial_strain": ea, "det_min": short}
            self.d.setdefault("short_wave_loss", None)
        if self.d["onset"] is None and acoustic["det_min"] <= 0:
            self.d["onset"] = {"step": step, "axial_strain": ea, **acoustic, **incipient()}
        if (self.d["onset"] is not None and self.d.get("onset_band") is None
                and acoustic["n_points"] > 0):
            self.d["onset_band"] = {"step": step, "axial_strain": ea, **acoustic}
        out_rate = band.rate_out_band if np.isfinite(band.rate_out_band) else 0.0
        self.d["diffuse"] = self.d["diffuse"] or out_rate >= 0.1 * setup.axial_rate
        seg = band.dominant
        if (self.d["localization"] is None and self.d["diffuse"] and seg is not None
                and band.rate_in_band >= setup.band["localized_ratio"] * out_rate
                and seg.length >= setup.band["min_length_fraction"] * setup.width
                and seg.length >= 4.0 * seg.width):
            self.d["localization"] = {"step": step, "axial_strain": ea,
                                      "band_angle_deg": seg.acute_deg,
                                      "inclination_deg": seg.inclination_deg, "acoustic": acoustic}


def matching_conjugate(acoustic, measured):
    """Acute angle [deg] of the acoustic conjugate leaning like the measured band (median over
    the band's Gauss points, see `Measures.acoustic`, or, when no cell is in the band
    yet, the conjugates at the point of minimal det A); the two conjugates lean opposite ways
    (e.g. 57° and 123°); without a measured band, the mean of their acute angles."""
    if not acoustic:
        return None
    right, left = acoustic.get("right_deg"), acoustic.get("left_deg")
    if right is None and left is None:        # no band yet at onset: the minimising point
        right, left = sorted(acoustic["inclinations_deg"])
    acutes = [a if a < 90 else 180.0 - a for a in (right, left) if a is not None]
    if measured is None or not acutes:
        return float(np.mean(acutes)) if acutes else None
    pick = right if measured["inclination_deg"] < 90.0 else left
    pick = pick if pick is not None else (left if right is None else right)
    return float(min(pick, 180.0 - pick)) if np.isfinite(pick) else None


def chord_fraction(segment, width, height):
    """Length of a fitted band segment over the chord of its line through the width × height
    sample [m]: ≈ 1 when the band crosses the sample from boundary to boundary."""
    t = np.radians(segment.inclination_deg)
    d = np.array([np.cos(t), np.sin(t)])
    c = np.asarray(segment.center, dtype=float)
    lo, hi = -np.inf, np.inf
    for k, size in enumerate((width, height)):
        if abs(d[k]) > 1e-12:
            a, b = sorted(((0.0 - c[k]) / d[k], (size - c[k]) / d[k]))
            lo, hi = max(lo, a), min(hi, b)
    return float(segment.length / (hi - lo)) if hi > lo else float("nan")
