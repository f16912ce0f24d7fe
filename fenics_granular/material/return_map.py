"""Backward-Euler return map of the non-associative cone and its consistent tangent,
vectorised over all points at once.

Trial σtr = σn + C:(ε − εn).  Plastic flow Δεp = Δλ (β/3 1 + √(3/2) n̂) gives Δεs = Δλ,
Δεv = β Δλ, q = qtr − 3GΔλ, p = ptr − KβΔλ.  Consistency with β and μ̄ both implicit,

    r(Δλ) = qtr − 3GΔλ + [β(εs,n + Δλ) + μ̄(Δλ/Δt)] (ptr − K β(εs,n + Δλ) Δλ) = 0,

is one scalar equation per point, solved by Newton safeguarded by bisection inside the bracket
[0, qtr/3G] (the right end is where q reaches 0).  If p is still >= 0 there, no cone state
exists and the point returns to the apex σ = 0 (cohesionless), whose tangent is zero.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..errors import ParameterError, require
from .tensors import SQRT32, elastic_matrix, identity

ELASTIC, CONE, APEX = 0, 1, 2
SQRT6 = np.sqrt(6.0)


@dataclass
class State:
    """Per-point state at the last accepted step (committed only after convergence).

    stress, strain: Mandel rows (N, ncomp) [Pa], [-]; eps_s: accumulated plastic shear strain;
    eps_v: plastic volumetric strain (> 0 dilation); rate: last plastic ε̇s [1/s]."""

    stress: np.ndarray
    strain: np.ndarray
    eps_s: np.ndarray
    eps_v: np.ndarray
    rate: np.ndarray

    @classmethod
    def initial(cls, n, ncomp=6, stress=None):
        s = np.zeros((n, ncomp))
        if stress is not None:
            s[:] = stress
        return cls(s, np.zeros((n, ncomp)), np.zeros(n), np.zeros(n), np.zeros(n))

    def commit(self, update):
        self.stress[:] = update.stress
        self.strain[:] = update.strain
        self.eps_s[:] = update.eps_s
        self.eps_v[:] = update.eps_v
        self.rate[:] = update.rate

    def copy(self):
        return State(*(a.copy() for a in (self.stress, self.strain, self.eps_s, self.eps_v, self.rate)))


@dataclass
class Update:
    """Result of one return map: trial values for the step, not yet committed."""

    strain: np.ndarray
    stress: np.ndarray
    _tangent: object            # (N, nc, nc) array, or a callable that builds it on first use
    eps_s: np.ndarray
    eps_v: np.ndarray
    rate: np.ndarray
    mu_bar: np.ndarray
    beta: np.ndarray
    regime: np.ndarray          # ELASTIC, CONE or APEX per point
    iterations: np.ndarray      # local Newton iterations per point
    residuals: list = field(default_factory=list)  # max relative |r| over points, per iteration
    failed: int = 0             # points whose local Newton did not converge

    @property
    def ok(self):
        return self.failed == 0

    @property
    def tangent(self):
        """dσ/dε (N, ncomp, ncomp), built on first access: a Newton loop's last residual
        evaluation, which needs no Jacobian, then never pays for it."""
        if callable(self._tangent):
            self._tangent = self._tangent()
        return self._tangent

    @tangent.setter
    def tangent(self, value):
        self._tangent = value


def _consistency(mat, p_tr, q_tr, eps_s0, dl, dt):
    """r, dr/dΔλ and the laws' values at Δλ (arrays over the points given)."""
    K, G = mat.K, mat.G
    b, db = mat.beta_law(eps_s0 + dl)
    m, dm = mat.mu_bar_law(dl / dt)
    dm = dm / dt
    mu = b + m
    p = p_tr - K * b * dl
    r = q_tr - 3.0 * G * dl + mu * p
    dr = -3.0 * G + (db + dm) * p - mu * K * (b + db * dl)
    return r, dr, b, db, mu, m, p


def return_map(mat, state, strain, dt, *, tangent=True, guess=None, out=None, tol=1e-12, maxiter=30):
    """Return-map all points of `state` to total strain `strain` (N, ncomp) over time step `dt` [s].

    `guess` (N,) optional starting Δλ per point (only its cone points are used).
    `out`: an earlier `Update` of the same shape whose tangent array is overwritten (saves
    allocating and first-touching N·ncomp² floats at every Newton iteration).
    The tangent is built lazily, on the first access of `Update.tangent`.
    Returns an `Update`; `tangent` (N, ncomp, ncomp) is dσ/dε, non-symmetric on the cone."""
    strain = np.asarray(strain, dtype=float)
    require("dt", dt, np.isfinite(dt) and dt > 0, "> 0 (s)")
    bad = ~np.isfinite(strain).all(axis=1)
    if bad.any():
        raise ParameterError(f"strain is not finite at {int(bad.sum())} point(s), first index "
                             f"{int(np.argmax(bad))}; expected finite numbers")
    n, nc = strain.shape
    K, G = mat.K, mat.G
    one = identity(nc)
    C = elastic_matrix(K, G, nc)

    # σtr = σn + K tr(Δε) 1 + 2G dev(Δε), without a BLAS call (one core, no threads)
    d_eps = strain - state.strain
    d_vol = d_eps[:, :3].sum(axis=1)
    sig = state.stress + 2.0 * G * d_eps
    sig[:, :3] += ((K - 2.0 * G / 3.0) * d_vol)[:, None]
    p_tr = sig[:, :3].sum(axis=1) / 3.0
    s_tr = sig - p_tr[:, None] * one
    q_tr = SQRT32 * np.sqrt(np.einsum("ij,ij->i", s_tr, s_tr))

    beta, _ = mat.beta_law(state.eps_s)
    mu_bar = np.full(n, float(mat.mu_bar_law(0.0)[0]))
    f_tr = q_tr + (beta + mu_bar) * p_tr
    plastic = f_tr > 1e-14 * (q_tr + np.abs(p_tr))

    eps_s = state.eps_s.copy()
    eps_v = state.eps_v.copy()
    rate = np.zeros(n)
    regime = np.zeros(n, dtype=np.int8)
    iterations = np.zeros(n, dtype=np.int32)
    residuals = []

    pl = np.flatnonzero(plastic)
    dl_max = q_tr[pl] / (3.0 * G)
    b_hi, _ = mat.beta_law(state.eps_s[pl] + dl_max)
    to_apex = (p_tr[pl] - K * b_hi * dl_max >= 0.0) | (q_tr[pl] <= 0.0)
    cone, apex = pl[~to_apex], pl[to_apex]

    # cone: safeguarded Newton on r(Δλ), shrinking the active set as points converge
    pc, qc, e0 = p_tr[cone], q_tr[cone], state.eps_s[cone]
    lo, hi = np.zeros(len(cone)), qc / (3.0 * G)
    # warm start: the caller's Δλ (e.g. from the previous global iteration), else the last
    # step's plastic rate, else the linear cone return with the laws frozen
    linear = f_tr[cone] / (3.0 * G + K * (beta[cone] + mu_bar[cone]) * beta[cone])
    warm = state.rate[cone] * dt if guess is None else guess[cone]
    dl = np.clip(np.where(warm > 0, warm, linear), 0.0, hi)
    act = np.arange(len(cone))
    rate_scale = 1.0 / (dt * mat.rate_star) if mat.model != "rate-independent" else 0.0
    for it in range(1, maxiter + 1):
        r, dr, _, _, mu, _, p = _consistency(mat, pc[act], qc[act], e0[act], dl[act], dt)
        # relative to the returned stress μ|p|, not to qtr: with stiff elasticity qtr ≫ q and a
        # qtr-relative test leaves stress errors far above the global Newton tolerance; the
        # floor is the round-off of r's cancelling terms
        rel = np.abs(r) / np.maximum(mu * np.abs(p), 1e-300)
        residuals.append(float(rel.max()) if len(act) else 0.0)
        iterations[cone[act]] = it
        done = np.abs(r) <= tol * mu * np.abs(p) + 8 * np.finfo(float).eps * (qc[act] + mu * np.abs(pc[act]))
        act, r, dr = act[~done], r[~done], dr[~done]
        if len(act) == 0:
            break
        lo[act] = np.where(r > 0, dl[act], lo[act])
        hi[act] = np.where(r < 0, dl[act], hi[act])
        # Newton on (1 + Δλ/(Δt ε̇s*))·r, same root: it clears the rational pole of Eq 2.10
        # and leaves r nearly quadratic in Δλ (far fewer bisections at the first plastic step)
        w = 1.0 + dl[act] * rate_scale
        dr = w * dr + rate_scale * r
        step = dl[act] - w * r / np.where(dr < 0, dr, -1.0)
        inside = (dr < 0) & (step > lo[act]) & (step < hi[act])
        dl[act] = np.where(inside, step, 0.5 * (lo[act] + hi[act]))
    failed = len(act)

    _, dr, b, db, mu, m, _ = _consistency(mat, pc, qc, e0, dl, dt)
    a = 3.0 * G * dl / qc
    stress = sig.copy()
    stress[cone] = (1.0 - a)[:, None] * s_tr[cone] + (pc - K * b * dl)[:, None] * one
    eps_s[cone] = e0 + dl
    eps_v[cone] += b * dl
    rate[cone] = dl / dt
    beta[cone], mu_bar[cone] = b, m
    regime[cone] = CONE

    # apex: all trial elastic strain becomes plastic
    dl_apex = q_tr[apex] / (3.0 * G)
    stress[apex] = 0.0
    eps_s[apex] += dl_apex
    eps_v[apex] += p_tr[apex] / K
    rate[apex] = dl_apex / dt
    beta[apex] = mat.beta_law(eps_s[apex])[0]
    mu_bar[apex] = mat.mu_bar_law(rate[apex])[0]
    regime[apex] = APEX

    T = None
    if tangent:
        buf = out._tangent if out is not None and not callable(out._tangent) else None
        T = buf if buf is not None and buf.shape == (n, nc, nc) else None
        args = (C, regime, cone, s_tr[cone], qc, a, dl, b, db, mu, dr, K, G)
        T = partial(_tangent, np.empty((n, nc, nc)) if T is None else T, *args)
    return Update(strain.copy(), stress, T, eps_s, eps_v, rate, mu_bar, beta, regime, iterations,
                  residuals, failed)


def _tangent(T, C, regime, cone, s_tr, q_tr, a, dl, b, db, mu, dr, K, G):
    """dσ/dε: C at elastic points, 0 at the apex, on the cone

        C − 2Ga I_dev + 2Ga n̂⊗n̂ + (√6 G n̂ + K(β + β'Δλ) 1) ⊗ (√6 G n̂ + μK 1) / r'

    with a = 3GΔλ/qtr; r' = dr/dΔλ carries the rate and dilatancy evolution terms."""
    n, nc = len(regime), C.shape[0]
    on_cone = len(cone) == n
    if not on_cone:
        T[:] = C
        T[regime == APEX] = 0.0
        if len(cone) == 0:
            return T
    # C − 2Ga I_dev = (2G − 2Ga) I + (K − (2G − 2Ga)/3) 1⊗1, so the cone tangent is a diagonal
    # plus three dyads: one batched matmul writes it, no (N, nc, nc) temporaries
    nhat = s_tr * (SQRT32 / q_tr)[:, None]
    diag = 2.0 * G * (1.0 - a)
    left = np.zeros((len(cone), nc, 3))
    right = np.zeros((len(cone), 3, nc))
    left[:, :, 0] = SQRT6 * G * nhat
    right[:, 0, :] = left[:, :, 0] / dr[:, None]
    left[:, :3, 0] += (K * (b + db * dl))[:, None]
    right[:, 0, :3] += (K * mu / dr)[:, None]
    left[:, :, 1] = nhat
    right[:, 1, :] = (2.0 * G * a)[:, None] * nhat
    left[:, :3, 2] = 1.0
    right[:, 2, :3] = (K - diag / 3.0)[:, None]
    Tc = T if on_cone else np.empty((len(cone), nc, nc))
    np.matmul(left, right, out=Tc)
    Tc.reshape(len(cone), nc * nc)[:, ::nc + 1] += diag[:, None]
    if not on_cone:
        T[cone] = Tc
    return T
