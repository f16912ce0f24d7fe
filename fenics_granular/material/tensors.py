"""Mandel vectors of symmetric tensors, tension positive.

6 components: [xx, yy, zz, √2 yz, √2 xz, √2 xy] (general 3D).
4 components: [xx, yy, zz, √2 xy] — the plane-strain subspace (yz = xz = 0), which isotropic
elasticity and the radial cone return leave invariant, so the same formulas apply.
In Mandel form a:b is a plain dot product and a 4th-order tensor is an ncomp × ncomp matrix.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

SQRT2 = np.sqrt(2.0)
SQRT23 = np.sqrt(2.0 / 3.0)
SQRT32 = np.sqrt(1.5)


def identity(ncomp: int) -> np.ndarray:
    """Mandel vector of the 2nd-order identity 1."""
    one = np.zeros(ncomp)
    one[:3] = 1.0
    return one


def dev_projector(ncomp: int) -> np.ndarray:
    """I_dev = I − (1/3) 1⊗1 as an ncomp × ncomp matrix."""
    one = identity(ncomp)
    return np.eye(ncomp) - np.outer(one, one) / 3.0


def elastic_matrix(K: float, G: float, ncomp: int) -> np.ndarray:
    """C = K 1⊗1 + 2G I_dev."""
    one = identity(ncomp)
    return K * np.outer(one, one) + 2.0 * G * dev_projector(ncomp)


def mean(a: np.ndarray) -> np.ndarray:
    """tr(a)/3 of Mandel rows (…, ncomp)."""
    return a[..., :3].sum(axis=-1) / 3.0


def deviator(a: np.ndarray) -> np.ndarray:
    """The deviatoric part of Mandel rows (..., 4|6): the mean of the normal components removed."""
    d = np.array(a, dtype=float, copy=True)
    d[..., :3] -= mean(a)[..., None]
    return d


def norm(a: npt.ArrayLike) -> np.ndarray:
    """The Euclidean norm of Mandel rows over the last axis (the Frobenius norm of the tensor)."""
    return np.sqrt(np.einsum("...i,...i->...", a, a))


def p_q(stress: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p = tr σ/3 and q = √(3/2)‖dev σ‖ (Eq 2.1)."""
    return mean(stress), SQRT32 * norm(deviator(stress))


def strain_invariants(strain: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """εv = tr ε and εs = √(2/3)‖dev ε‖ (Eq 2.3)."""
    return 3.0 * mean(strain), SQRT23 * norm(deviator(strain))


def to_matrix(a: npt.ArrayLike) -> np.ndarray:
    """Mandel rows (…, 4|6) → symmetric 3×3 matrices (…, 3, 3)."""
    a = np.asarray(a, dtype=float)
    m = np.zeros(a.shape[:-1] + (3, 3))
    for i in range(3):
        m[..., i, i] = a[..., i]
    off = [(1, 2), (0, 2), (0, 1)] if a.shape[-1] == 6 else [(0, 1)]
    for k, (i, j) in enumerate(off):
        m[..., i, j] = m[..., j, i] = a[..., 3 + k] / SQRT2
    return m


def from_matrix(m: npt.ArrayLike, ncomp: int = 6) -> np.ndarray:
    """Symmetric 3×3 matrices (..., 3, 3) → Mandel rows (..., ncomp) (shear components × √2)."""
    m = np.asarray(m, dtype=float)
    off = [(1, 2), (0, 2), (0, 1)] if ncomp == 6 else [(0, 1)]
    cols = [m[..., i, i] for i in range(3)] + [SQRT2 * m[..., i, j] for i, j in off]
    return np.stack(cols, axis=-1)


def principal(a: npt.ArrayLike) -> np.ndarray:
    """Principal values, ascending (most compressive first under tension-positive)."""
    return np.linalg.eigvalsh(to_matrix(a))


def elastic_trial(stress0: np.ndarray, d_eps: np.ndarray, K: float, G: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The elastic trial σ0 + C:Δε of Mandel rows (N, ncomp) [Pa] as (dev σtr (N, ncomp),
    p (N,), ‖dev σtr‖ (N,)) [Pa]."""
    sig = stress0 + 2.0 * G * d_eps
    sig[:, :3] += ((K - 2.0 * G / 3.0) * d_eps[:, :3].sum(axis=1))[:, None]
    p = sig[:, :3].sum(axis=1) / 3.0
    s_tr = sig - p[:, None] * identity(sig.shape[1])
    return s_tr, p, np.sqrt(np.einsum("ij,ij->i", s_tr, s_tr))
