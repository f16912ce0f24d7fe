"""Localization (bifurcation) analysis from the acoustic tensor of a plane-strain tangent.

A planar band with unit normal n can form when the acoustic tensor A(n)_jk = n_i C_ijkl n_l of
the tangent C = dσ/dε loses positive definiteness, i.e. when min_n det A(n) <= 0 (Rudnicki &
Rice 1975).  In plane strain only normals in the x–y plane matter (the out-of-plane row of A
decouples), so A is 2×2 and n = (cos φ, sin φ).

Angle conventions used everywhere in `fenics_granular.analysis`:

- φ is the angle of the band *normal* from the +x (horizontal, lateral) axis, counter-clockwise.
- A band *inclination* is the angle of the band plane from the horizontal, in [0°, 180°),
  counter-clockwise: inclination = (φ + 90°) mod 180°.  Its acute reading ("63° from the
  horizontal", as the paper reports) is min(a, 180° − a).
- Rudnicki–Rice's θ is the angle between the band normal and the most compressive principal
  axis σ1, which equals the angle between the band plane and the least compressive axis σ3.
  Under axial (y) compression σ3 is the lateral x axis, so θ_RR is directly the acute
  inclination from the horizontal.

Tangents are Mandel matrices, tension positive: 4 components [xx, yy, zz, √2 xy] (the
material package's plane-strain layout) or 3 components [xx, yy, √2 xy] (in-plane only).
Everything is vectorised over leading point axes.
"""
from __future__ import annotations

import numpy as np

from ..errors import require
from ..material.tensors import deviator, principal

SQRT2 = np.sqrt(2.0)
_IN_PLANE = {3: [0, 1, 2], 4: [0, 1, 3]}
_PAIR = np.array([[0, 2], [2, 1]])          # (i, j) -> in-plane Mandel index
_WEIGHT = np.array([1.0, 1.0, SQRT2])


def in_plane_tensor(tangent):
    """Mandel tangent (..., 3|4, 3|4) → the in-plane 4th-order tensor C_ijkl (..., 2, 2, 2, 2)."""
    T = np.asarray(tangent, dtype=float)
    nc = T.shape[-1]
    require("tangent shape", T.shape, T.ndim >= 2 and T.shape[-2] == nc and nc in _IN_PLANE,
            "(..., 3, 3) [xx, yy, √2xy] or (..., 4, 4) [xx, yy, zz, √2xy]")
    idx = _IN_PLANE[nc]
    D = T[..., idx, :][..., :, idx] / np.outer(_WEIGHT, _WEIGHT)
    return D[..., _PAIR[:, :, None, None], _PAIR[None, None, :, :]]


def normals(phi_deg):
    phi = np.radians(np.asarray(phi_deg, dtype=float))
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1)


def acoustic_tensor(tangent, phi_deg):
    """A(n) (..., M, 2, 2) for the normal angles `phi_deg` (M,) [degrees from +x]."""
    C = in_plane_tensor(tangent)
    n = normals(np.atleast_1d(phi_deg))
    return np.einsum("mi,...ijkl,ml->...mjk", n, C, n)


def acoustic_det(tangent, phi_deg):
    """det A(n) (..., M).  For isotropic elasticity it is (λ + 2G)·G at every angle."""
    A = acoustic_tensor(tangent, phi_deg)
    return A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]


def det_coefficients(tangent):
    """det A(φ) = Σ_k d_k cos^(4−k)φ sin^kφ: the five coefficients (..., 5).

    A(n) = c²P + cs Q + s²R with P_jk = C_xjkx, Q_jk = C_xjky + C_yjkx, R_jk = C_yjky, and
    det(ΣαᵢXᵢ) = Σᵢⱼ αᵢαⱼ d(Xᵢ, Xⱼ) with d(X, Y) = X00 Y11 − X01 Y10.  Evaluating the quartic is
    far cheaper than forming A on an angle grid for every Gauss point."""
    C = in_plane_tensor(tangent)
    P, R = C[..., 0, :, :, 0], C[..., 1, :, :, 1]
    Q = C[..., 0, :, :, 1] + C[..., 1, :, :, 0]

    def d(X, Y):
        return X[..., 0, 0] * Y[..., 1, 1] - X[..., 0, 1] * Y[..., 1, 0]

    return np.stack([d(P, P), d(P, Q) + d(Q, P), d(P, R) + d(R, P) + d(Q, Q),
                     d(Q, R) + d(R, Q), d(R, R)], axis=-1)


def _quartic(coef, phi_deg):
    """Evaluate det A from `det_coefficients` (P, 5) at angles phi (M,) → (P, M), or at
    per-point angles (P, k) → (P, k)."""
    phi = np.radians(np.asarray(phi_deg, dtype=float))
    c, s = np.cos(phi), np.sin(phi)
    basis = np.stack([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4], axis=-1)
    if basis.ndim == 2:
        return coef @ basis.T
    return np.einsum("pk,pmk->pm", coef, basis)


def inclination_from_normal(phi_deg):
    """Band-plane inclination from the horizontal in [0, 180) for a normal at `phi_deg`."""
    return np.mod(np.asarray(phi_deg, dtype=float) + 90.0, 180.0)


def acute(inclination_deg):
    """Acute reading min(a, 180 − a) of an inclination a in [0, 180)."""
    a = np.mod(np.asarray(inclination_deg, dtype=float), 180.0)
    return np.minimum(a, 180.0 - a)


def _fourier_map():
    """5×5 matrix taking the monomial coefficients of `det_coefficients` to the Fourier ones
    [A0, A2, B2, A4, B4] of det A(φ) = A0 + A2 cos 2φ + B2 sin 2φ + A4 cos 4φ + B4 sin 4φ
    (exact: both span the same space; fitted at nine angles)."""
    phi = np.radians(np.arange(9) * 20.0)
    c, s = np.cos(phi), np.sin(phi)
    mono = np.stack([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4], axis=-1)
    four = np.stack([np.ones_like(phi), np.cos(2 * phi), np.sin(2 * phi), np.cos(4 * phi),
                     np.sin(4 * phi)], axis=-1)
    return np.linalg.lstsq(four, mono, rcond=None)[0]


_FOURIER = _fourier_map()


def _newton_minimum(four, phi_deg, h_deg, iterations=6):
    """Refine local minima of det A at `phi_deg` (P, k) by Newton on dD/dφ from the Fourier
    coefficients `four` (P, 5); steps limited to the bracketing grid spacing `h_deg`."""
    phi = np.radians(phi_deg)
    A2, B2, A4, B4 = (four[:, i, None] for i in range(1, 5))
    for _ in range(iterations):
        c2, s2, c4, s4 = np.cos(2 * phi), np.sin(2 * phi), np.cos(4 * phi), np.sin(4 * phi)
        d1 = -2 * A2 * s2 + 2 * B2 * c2 - 4 * A4 * s4 + 4 * B4 * c4
        d2 = -4 * A2 * c2 - 4 * B2 * s2 - 16 * A4 * c4 - 16 * B4 * s4
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(d2 > 0, -d1 / d2, 0.0)
        phi = phi + np.clip(step, -np.radians(h_deg), np.radians(h_deg))
    return np.degrees(phi)


def localization(tangent, scale=None, resolution_deg=2.0):
    """Minimise det A(φ) over band normals, for every point.

    Returns a dict of arrays over the leading point axes:

    - ``det_min``: min det A divided by `scale` (e.g. the elastic (λ + 2G)G; default: the
      maximum of det A over φ at that point); <= 0 means the tangent admits a band (loss of
      ellipticity);
    - ``phi_deg``: (..., 2) normals of the two lowest local minima (conjugate bands) [°], NaN
      where det has a single minimum;
    - ``inclination_deg``: (..., 2) the corresponding band inclinations from the horizontal [°];
    - ``det_at``: (..., 2) normalised det A at those two minima.

    det A(φ) is a trigonometric polynomial with harmonics 0, 2φ and 4φ, so it has at most two
    minima per 180°: they are bracketed on a `resolution_deg` grid, then refined by Newton on
    its derivative (from its Fourier coefficients) to round-off."""
    T = np.asarray(tangent, dtype=float)
    lead = T.shape[:-2]
    T = T.reshape((-1,) + T.shape[-2:])
    phi = np.arange(0.0, 180.0, resolution_deg)
    coef = det_coefficients(T)                              # (P, 5)
    det = _quartic(coef, phi)                               # (P, M)
    norm = np.max(np.abs(det), axis=1) if scale is None else np.broadcast_to(
        np.asarray(scale, dtype=float), lead).reshape(-1)
    # local minima on the periodic grid (period 180°)
    left, right = np.roll(det, 1, axis=1), np.roll(det, -1, axis=1)
    is_min = (det <= left) & (det < right)
    masked = np.where(is_min, det, np.inf)
    order = np.argpartition(masked, 1, axis=1)[:, :2]       # the two lowest local minima
    P = T.shape[0]
    rows = np.arange(P)[:, None]
    # a det constant over φ (isotropic elastic points) has no band direction, only round-off minima
    varies = (det.max(axis=1) - det.min(axis=1)) > 1e-9 * np.abs(det).max(axis=1)
    found = np.isfinite(masked[rows, order]) & varies[:, None]
    best = _newton_minimum(coef @ _FOURIER.T, phi[order], resolution_deg)
    det_best = _quartic(coef, best) / norm[:, None]
    best = np.mod(best, 180.0)
    # sort the pair by det so column 0 is the global minimum
    swap = det_best[:, 1] < det_best[:, 0]
    for a in (best, det_best, found):
        a[swap] = a[swap][:, ::-1]
    best = np.where(found, best, np.nan)
    det_best = np.where(found, det_best, np.nan)
    out = {
        # the refined minima where there are any (a grid value would depend on the resolution)
        "det_min": np.where(found.any(axis=1), np.where(found, det_best, np.inf).min(axis=1),
                            det.min(axis=1) / norm),
        "phi_deg": best,
        "inclination_deg": inclination_from_normal(best),
        "det_at": det_best,
    }
    return {k: v.reshape(lead + v.shape[1:]) for k, v in out.items()}


def rudnicki_rice(mu, beta, N, nu):
    """Rudnicki–Rice (1975) prediction for the cone F = q + μp, Q = q + βp (q = √(3 J2)).

    With μ_R = μ/√3, β_R = β/√3 (their coefficients on τ̄ = √J2) and N = s_II/τ̄ the
    intermediate principal deviatoric stress over τ̄ (tension positive)::

      α = [(2/3)(1+ν)(μ_R+β_R) − N(1−2ν)] / √(4−3N²),
      θ = 45° + ½ arcsin α   (band plane from the σ3 axis = from the horizontal under axial
                              compression; NaN when |α| > 1),
      h_crit/G = (1+ν)/(9(1−ν))·(β_R−μ_R)² − (1+ν)/2·(N + (β_R+μ_R)/3)².

    h is the slope dτ̄/dγ̄ᵖ of the yield stress at fixed pressure, γ̄ᵖ = √3 εs; for this cone
    h = −p·dμ/dεs / 3 (see `hardening_modulus`)."""
    mu_r, beta_r = np.asarray(mu) / np.sqrt(3.0), np.asarray(beta) / np.sqrt(3.0)
    N = np.asarray(N, dtype=float)
    alpha = (((2.0 / 3.0) * (1.0 + nu) * (mu_r + beta_r) - N * (1.0 - 2.0 * nu))
             / np.sqrt(4.0 - 3.0 * N**2))
    with np.errstate(invalid="ignore"):
        theta = 45.0 + 0.5 * np.degrees(np.arcsin(alpha))
    h_crit = ((1.0 + nu) / (9.0 * (1.0 - nu)) * (beta_r - mu_r) ** 2
              - 0.5 * (1.0 + nu) * (N + (beta_r + mu_r) / 3.0) ** 2)
    return {"alpha": alpha, "theta_deg": theta, "h_crit_over_G": h_crit}


def hardening_modulus(p, dmu_deps_s):
    """Rudnicki–Rice h = dτ̄/dγ̄ᵖ [Pa] of F = q + μ(εs) p at pressure p [Pa] (tension positive).

    F/√3 = τ̄ + μ_R p, and γ̄ᵖ = √3 εs, so dτ̄ = −(dμ/dεs) p dεs /√3 = −(dμ/dεs) p dγ̄ᵖ / 3."""
    return -np.asarray(p) * np.asarray(dmu_deps_s) / 3.0


def intermediate_deviator_ratio(stress):
    """N = s_II / √J2 for Mandel stress rows (tension positive)."""
    s = principal(deviator(stress))
    return s[..., 1] / np.sqrt(0.5 * np.sum(s * s, axis=-1))
