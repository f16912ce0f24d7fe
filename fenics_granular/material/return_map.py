"""Backward-Euler return map of the non-associative cone and its consistent tangent,
vectorised over the points (no Python loop over points), in blocks of BLOCK points.

Trial σtr = σn + C:(ε − εn).  Plastic flow Δεp = Δλ (β/3 1 + √(3/2) n̂) gives Δεs = Δλ,
Δεv = β Δλ, q = qtr − 3GΔλ, p = ptr − KβΔλ.  Consistency with β and μ̄ both implicit,

    r(Δλ) = qtr − 3GΔλ + [β(εs,n + Δλ) + μ̄(Δλ/Δt)] (ptr − K β(εs,n + Δλ) Δλ) = 0,

is one scalar equation per point, solved by Newton safeguarded by bisection inside the bracket
[0, qtr/3G] (the right end is where q reaches 0).  If p is still >= 0 there, no cone state
exists and the point returns to the apex σ = 0 (cohesionless), whose tangent is zero.

Speed (issue 12): a block's temporaries are small and malloc reuses them, where arrays of all
N points would be fresh memory at every call (page faults cost more than the arithmetic); a
block whose points are all on the cone works on slices, not gathers; the local Newton
compresses its arrays only when points converge and keeps the laws' values at the root.

This module is the kernel, `cone_return(step, state, strain)` on a `ConeStep` (the moduli, the
two evolution laws, dt); `granular.return_map(law, state, strain, dt)` checks its input and
builds the step from a `GranularLaw`, which evaluates through it.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from .coupling import coupling_blocks
from .law import Response
from .tensors import SQRT32, elastic_matrix

if TYPE_CHECKING:
    from collections.abc import Callable

    from .law import LawState

ELASTIC, CONE, APEX = 0, 1, 2
SQRT6 = np.sqrt(6.0)
EPS8 = 8 * np.finfo(float).eps
BLOCK = 8192   # points per block (64 KiB a temporary): 4096 to 32768 measured within noise


@dataclass(frozen=True)
class ConeStep:
    """What every block of one return map shares: the moduli K, G [Pa], the two evolution laws
    β(εs) and μ̄(ε̇s) (fetched once) and the time step dt [s]."""

    K: float
    G: float
    beta: Callable
    mu_bar: Callable
    dt: float
    rate_scale: float   # 1/(Δt ε̇s*), the weight that clears Eq 2.10's pole; 0 if rate-independent
    g: float = 0.0      # gradient modulus of `material.gradient` (0: the local law)

    def consistency(self, p_tr: np.ndarray, q_tr: np.ndarray, eps_s0: np.ndarray,
                    dl: np.ndarray, c0: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
        """r, dr/dΔλ and the laws' values at Δλ (arrays over the points given); `c0` =
        g(εs,n − ε̄) adds the gradient friction c0 + gΔλ to μ (None: the local law)."""
        K, G = self.K, self.G
        b, db = self.beta(eps_s0 + dl)
        m, dm = self.mu_bar(dl / self.dt)
        dm = dm / self.dt
        mu = b + m
        if c0 is not None:
            mu = mu + (c0 + self.g * dl)
            dm = dm + self.g
        p = p_tr - K * b * dl
        r = q_tr - 3.0 * G * dl + mu * p
        dr = -3.0 * G + (db + dm) * p - mu * K * (b + db * dl)
        return r, dr, b, db, mu, m, p


def cone_return(step: ConeStep, state: LawState, strain: np.ndarray, *, tangent: bool = True,
                guess: np.ndarray | None = None, out: Response | None = None,
                tol: float = 1e-12, maxiter: int = 30,
                ebar: np.ndarray | None = None) -> Response:
    """Return-map all points of `state` (history eps_s, eps_v, rate) to the finite total strain
    `strain` (N, ncomp) with the moduli and laws of `step` (`granular.return_map` checks the
    input and builds it).  `guess`, `out`, `tol`, `maxiter`: as `granular.return_map`; `ebar`
    (N,): ε̄ of the gradient friction g(εs − ε̄), g = step.g (None: the local law).

    The `Response` has history eps_s, eps_v, rate, extra mu_bar, beta, regime per point, the
    local `iterations` and `residuals`; its tangent (and, with `ebar`, its coupling blocks)
    is built on first access."""
    n, nc = strain.shape
    g = step.g
    upd = Response(np.empty((n, nc)), strain.copy(), None,
                   {"eps_s": state.eps_s.copy(), "eps_v": state.eps_v.copy(), "rate": np.zeros(n)},
                   extra={"mu_bar": np.empty(n), "beta": np.empty(n),
                          "regime": np.zeros(n, dtype=np.int8)},
                   iterations=np.zeros(n, dtype=np.int32))
    keep = np.empty((nc + 5, n)) if tangent else None   # what the lazy tangent needs, per point
    for start in range(0, max(n, 1), BLOCK):
        sl = slice(start, min(start + BLOCK, n))
        c0 = None if ebar is None else g * (state.eps_s[sl] - ebar[sl])
        residuals, failed = _map_block(step, state, upd, sl, guess, keep, tol, maxiter, c0)
        upd.residuals = _merge_max(upd.residuals, residuals)
        upd.failed += failed
    if tangent:
        upd.tangent = partial(_tangent, _buffer(out, n, nc), elastic_matrix(step.K, step.G, nc),
                              upd.regime, keep, step)
        if ebar is not None:
            upd.coupling = partial(coupling_blocks, keep, upd, step)
    return upd


def _map_block(step, state, upd, sl, guess, keep, tol, maxiter, c0=None):
    """Return-map the points `sl` of `state` into the same rows of `upd` (and of `keep`, the
    tangent's data); `c0`: the points' gradient friction at Δλ = 0 (None: local).  Returns
    the block's residual history and its count of failed points."""
    d_eps = upd.strain[sl] - state.strain[sl]
    s_tr, p_tr, q_tr = _trial(step, state.stress[sl], d_eps, upd.stress[sl])
    eps_s0, beta, mu_bar = state.eps_s[sl], upd.beta[sl], upd.mu_bar[sl]
    beta[:] = step.beta(eps_s0)[0]
    mu_bar[:] = float(step.mu_bar(0.0)[0])
    f_tr = q_tr + (beta + mu_bar) * p_tr
    if c0 is not None:
        f_tr += c0 * p_tr
    plastic = f_tr > 1e-14 * (q_tr + np.abs(p_tr))
    dl_max = q_tr / (3.0 * step.G)
    p_end = p_tr - step.K * step.beta(eps_s0 + dl_max)[0] * dl_max    # p where q reaches 0
    apex = plastic & ((p_end >= 0.0) | (q_tr <= 0.0))
    if c0 is not None:
        # r(Δλ) has no root on the cone when r(q = 0) >= 0: the gradient friction can leave
        # μ <= 0 there (ε̄ far above εs,n, seen at global Newton iterates, not at solutions);
        # no shear strength, so the apex, as where p_end >= 0 (the same test for μ > 0)
        at = np.flatnonzero(plastic & ~apex)
        r_end = step.consistency(p_tr[at], q_tr[at], eps_s0[at], dl_max[at], c0[at])[0]
        apex[at[r_end >= 0.0]] = True
    cone = _select(plastic & ~apex)
    pc, qc, e0, hi = p_tr[cone], q_tr[cone], eps_s0[cone], dl_max[cone]
    # warm start: the caller's Δλ (e.g. from the previous global iteration), else the last
    # step's plastic rate, else the linear cone return with the laws frozen
    linear = f_tr[cone] / (3.0 * step.G + step.K * (beta[cone] + mu_bar[cone]) * beta[cone])
    warm = state.rate[sl][cone] * step.dt if guess is None else guess[sl][cone]
    dl = np.clip(np.where(warm > 0, warm, linear), 0.0, hi)
    its, laws, residuals, failed = _newton(step, pc, qc, e0, dl, hi, tol, maxiter,
                                           None if c0 is None else c0[cone])
    upd.iterations[sl][cone] = its
    a = _cone_update(step, upd, sl, cone, (s_tr[cone], pc, qc, e0), dl, laws)
    if keep is not None:   # str, qtr, a, β + β'Δλ, μ and r' (see _cone_tangent)
        dr, b, db, mu, _ = laws
        keep[:-5, sl][:, cone] = s_tr[cone].T
        for row, value in zip(keep[-5:, sl], (qc, a, b + db * dl, mu, dr)):
            row[cone] = value
    if apex.any():
        _apex(step, upd, sl, np.flatnonzero(apex), p_tr, q_tr)
    return residuals, failed


def _cone_update(step, upd, sl, cone, trial, dl, laws):
    """Radial return of the cone points of block `sl` (trial: their str, ptr, qtr, εs,n) by
    `dl` = Δλ, with `laws` at Δλ from `_newton`; returns a = 3GΔλ/qtr."""
    s_tr, p_tr, q_tr, eps_s0 = trial
    _, b, _, _, m = laws
    a = 3.0 * step.G * dl / q_tr
    stress = s_tr * (1.0 - a)[:, None]
    p = p_tr - step.K * b * dl
    for i in range(3):
        stress[:, i] += p
    upd.stress[sl][cone] = stress
    upd.eps_s[sl][cone] = eps_s0 + dl
    upd.eps_v[sl][cone] += b * dl
    upd.rate[sl][cone] = dl / step.dt
    upd.beta[sl][cone], upd.mu_bar[sl][cone] = b, m
    upd.regime[sl][cone] = CONE
    return a


def _trial(step, stress0, d_eps, sig):
    """σtr = σn + K tr(Δε) 1 + 2G dev(Δε) into `sig`; returns dev σtr, ptr and qtr.  Column by
    column: broadcasting one scalar per point over its few components is numpy's slow path."""
    K, G = step.K, step.G
    vol = (K - 2.0 * G / 3.0) * (d_eps[:, 0] + d_eps[:, 1] + d_eps[:, 2])
    np.multiply(d_eps, 2.0 * G, out=sig)
    sig += stress0
    for i in range(3):
        sig[:, i] += vol
    p_tr = (sig[:, 0] + sig[:, 1] + sig[:, 2]) / 3.0
    s_tr = sig.copy()
    for i in range(3):
        s_tr[:, i] -= p_tr
    return s_tr, p_tr, SQRT32 * np.sqrt(np.einsum("ij,ij->i", s_tr, s_tr))


def _newton(step, p_tr, q_tr, eps_s0, dl, hi, tol, maxiter, c0=None):
    """Newton on r(Δλ), safeguarded by bisection inside [0, hi], for the cone points of a block;
    `dl` (the start) becomes the root in place.  The arrays of the points still iterating are
    compressed only when some converge.  Returns the iterations per point, the laws at the root
    (rows r', β, β', μ, μ̄: no evaluation after the loop), the max relative |r| per iteration
    and the count of points not converged."""
    n = len(dl)
    its, root = np.full(n, maxiter, dtype=np.int32), np.empty((5, n))
    idx, lo, abs_p_tr = np.arange(n), np.zeros(n), np.abs(p_tr)
    P, Q, E, D, HI = p_tr, q_tr, eps_s0, dl.copy(), hi
    C = c0                                     # the gradient friction at Δλ = 0 (None: local)
    residuals = []
    for it in range(1, maxiter + 1):
        r, dr, b, db, mu, m, p = step.consistency(P, Q, E, D, C)
        # relative to the returned stress μ|p|, not to qtr: with stiff elasticity qtr ≫ q and a
        # qtr-relative test leaves stress errors far above the global Newton tolerance; the
        # floor is the round-off of r's cancelling terms
        abs_r, mu_p = np.abs(r), mu * np.abs(p)
        residuals.append(float((abs_r / np.maximum(mu_p, 1e-300)).max()) if len(D) else 0.0)
        done = abs_r <= tol * mu_p + EPS8 * (Q + mu * abs_p_tr)
        if done.any():
            fin, go = np.flatnonzero(done), np.flatnonzero(~done)  # index arrays: takes beat masks
            its[idx.take(fin)] = it
            _settle(dl, root, idx.take(fin), D.take(fin), (v.take(fin) for v in (dr, b, db, mu, m)))
            r, dr, P, Q, E, D, lo, HI, idx, abs_p_tr = (
                v.take(go) for v in (r, dr, P, Q, E, D, lo, HI, idx, abs_p_tr))
            C = None if C is None else C.take(go)
        if len(D) == 0:
            break
        lo = np.where(r > 0, D, lo)
        HI = np.where(r < 0, D, HI)
        # Newton on (1 + Δλ/(Δt ε̇s*))·r, same root: it clears the rational pole of Eq 2.10
        # and leaves r nearly quadratic in Δλ (far fewer bisections at the first plastic step)
        w = 1.0 + D * step.rate_scale
        dr = w * dr + step.rate_scale * r
        newton = D - w * r / np.where(dr < 0, dr, -1.0)
        inside = (dr < 0) & (newton > lo) & (newton < HI)
        D = np.where(inside, newton, 0.5 * (lo + HI))
    if len(D):   # not converged: the last iterate
        _settle(dl, root, idx, D, step.consistency(P, Q, E, D, C)[1:6])
    return its, root, residuals, len(D)


def _settle(dl, root, pts, D, laws):
    """Δλ and the laws' values at it, for the block's cone points `pts`."""
    dl[pts] = D
    for row, value in zip(root, laws):
        row[pts] = value


def _apex(step, upd, sl, apex, p_tr, q_tr):
    """Points with no cone state: all trial elastic strain becomes plastic, σ = 0."""
    dl = q_tr[apex] / (3.0 * step.G)
    upd.stress[sl][apex] = 0.0
    eps_s = upd.eps_s[sl]
    eps_s[apex] += dl
    upd.eps_v[sl][apex] += p_tr[apex] / step.K
    upd.rate[sl][apex] = dl / step.dt
    upd.beta[sl][apex] = step.beta(eps_s[apex])[0]
    upd.mu_bar[sl][apex] = step.mu_bar(upd.rate[sl][apex])[0]
    upd.regime[sl][apex] = APEX


def _select(mask):
    """The points where `mask` holds: a slice when it holds everywhere (views, no gathers)."""
    return slice(None) if mask.all() else np.flatnonzero(mask)


def _merge_max(a, b):
    """Per-iteration max of two residual histories (a block stops when its points converge)."""
    return [float(np.maximum(x, y)) for x, y in zip(a, b)] + a[len(b):] + b[len(a):]


def _buffer(out, n, nc):
    """The tangent array of `out` if it was built and has the shape, else a new one."""
    T = None if out is None else out.tangent_built()
    return T if T is not None and T.shape == (n, nc, nc) else np.empty((n, nc, nc))


def _tangent(T, C, regime, keep, step):
    """dσ/dε: C at elastic points, 0 at the apex, on the cone

        C − 2Ga I_dev + 2Ga n̂⊗n̂ + (√6 G n̂ + K(β + β'Δλ) 1) ⊗ (√6 G n̂ + μK 1) / r'

    with a = 3GΔλ/qtr; r' = dr/dΔλ carries the rate and dilatancy evolution terms."""
    for start in range(0, len(regime), BLOCK):
        sl = slice(start, start + BLOCK)
        cone = _select(regime[sl] == CONE)
        if not isinstance(cone, slice):
            T[sl] = C
            T[sl][regime[sl] == APEX] = 0.0
        T[sl][cone] = _cone_tangent(keep[:, sl][:, cone], step).transpose(2, 0, 1)
    return T


def _cone_tangent(keep, step):
    """The cone tangent of the points of `keep` (rows: str, qtr, a, β + β'Δλ, μ, r'), laid out
    (nc, nc, points) so that every operation runs along the points.  Expanded, it is

        α n̂⊗n̂ + γ n̂⊗1 + δ 1⊗n̂ + ε 1⊗1 + d I = n̂⊗(α n̂ + γ 1) + 1⊗(δ n̂ + ε 1) + d I,

    d = 2G(1 − a), α = 6G²/r' + 2Ga, γ = √6 GKμ/r', δ = √6 GK(β + β'Δλ)/r',
    ε = K²(β + β'Δλ)μ/r' + K − d/3."""
    K, G = step.K, step.G
    nc = len(keep) - 5
    q, a, slope, mu, dr = keep[nc:]
    n = keep[:nc] * (SQRT32 / q)
    d = 2.0 * G * (1.0 - a)
    km, kb = K * mu / dr, K * slope
    z = (6.0 * G * G / dr + 2.0 * G * a) * n
    z[:3] += SQRT6 * G * km
    y = (SQRT6 * G / dr * kb) * n
    y[:3] += kb * km + K - d / 3.0
    S = n[:, None, :] * z[None, :, :]
    S[:3] += y
    S.reshape(nc * nc, -1)[::nc + 1] += d
    return S
