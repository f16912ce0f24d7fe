"""The coupling blocks of the cone's return map with a gradient friction g(εs − ε̄).

With μ = β(εs) + μ̄(ε̇s) + g(εs − ε̄) (`material.gradient`), where ε̄ is a field the
finite-element problem solves for beside u, a point's return depends on the strain ε and on
ε̄.  The consistency r(Δλ; ε, ε̄) = 0 of `return_map` gives, by the implicit function theorem
(r' = dr/dΔλ, with the rate, dilatancy and gradient terms),

    ∂r/∂ε = √6 G n̂ + μK 1,     dΔλ/dε = −∂r/∂ε / r',
    ∂r/∂ε̄ = −g p,              dΔλ/dε̄ = g p / r',
    dσ/dε̄ = −(√6 G n̂ + K(β + β'Δλ) 1) dΔλ/dε̄,

since σ = (1 − 3GΔλ/qtr) dev σtr + (ptr − KβΔλ) 1 (n̂ = dev σtr/‖dev σtr‖, Mandel rows) and ε̄
enters σ only through Δλ.  The source of the ε̄ equation is the local εs = εs,n + Δλ, so
dεs/dε = dΔλ/dε and dεs/dε̄ = dΔλ/dε̄.  Elastic points: all blocks zero.  Apex points (σ = 0
whatever ε̄): dσ/dε̄ = dεs/dε̄ = 0, and dεs/dε is left at zero there, like the apex tangent (a
degenerate point: the Jacobian is inexact, the residual exact).
"""
from __future__ import annotations

import numpy as np

from .tensors import SQRT32

CONE = 1                  # return_map.CONE (not imported: return_map imports this module)
SQRT6 = np.sqrt(6.0)


def coupling_blocks(keep: np.ndarray, upd, step) -> dict[str, np.ndarray]:
    """The blocks above for every point of `upd` (a `Response` of `return_map.cone_return`;
    `step` its moduli K, G and gradient modulus g; `keep`: the return map's per-point rows str,
    qtr, a, β + β'Δλ, μ, r' of its cone points).  Returns source (N,) = εs,
    d_source_d_strain (N, ncomp), d_stress_d_nonlocal (N, ncomp) [Pa] and
    d_source_d_nonlocal (N,)."""
    n, nc = upd.stress.shape
    out = {"source": upd.eps_s, "d_source_d_strain": np.zeros((n, nc)),
           "d_stress_d_nonlocal": np.zeros((n, nc)), "d_source_d_nonlocal": np.zeros(n)}
    cone = np.flatnonzero(upd.regime == CONE)
    if len(cone) == 0:
        return out
    K, G = step.K, step.G
    k = keep[:, cone]
    q, _, slope, mu, dr = k[nc:]
    n_hat = k[:nc] * (SQRT32 / q)                       # (nc, points)
    p = upd.stress[cone, :3].sum(axis=1) / 3.0
    one = np.zeros((nc, 1))
    one[:3] = 1.0
    d_dl_d_ebar = step.g * p / dr
    out["d_source_d_strain"][cone] = (-(SQRT6 * G * n_hat + (K * mu) * one) / dr).T
    out["d_stress_d_nonlocal"][cone] = (-(SQRT6 * G * n_hat + (K * slope) * one) * d_dl_d_ebar).T
    out["d_source_d_nonlocal"][cone] = d_dl_d_ebar
    return out


def long_wave_tangent(tangent: np.ndarray, coupling: dict[str, np.ndarray]) -> np.ndarray:
    """dσ/dε (N, ncomp, ncomp) for deformation modes much longer than ℓ, where the field
    follows its source (ε̄ = εs): eliminating dε̄ = dεs = a·dε + b dε̄ from dσ = C dε + d dε̄
    gives C + d ⊗ a / (1 − b), with C = `tangent` (ε̄ held: the short-wave limit) and a, d, b
    the `coupling_blocks`.  In a uniform state this is the local law's tangent, so its acoustic
    tensor tells where the local law would localize; the short-wave one tells whether the
    gradient term keeps the problem elliptic at the scale of the mesh."""
    a, d = coupling["d_source_d_strain"], coupling["d_stress_d_nonlocal"]
    b = coupling["d_source_d_nonlocal"]
    return tangent + d[:, :, None] * (a / (1.0 - b)[:, None])[:, None, :]
