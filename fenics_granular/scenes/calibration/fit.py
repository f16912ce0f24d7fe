"""Least-squares fits of the §3.1 calibration, numpy only.

Eq 2.10, μ̄ = μ̄l (1 − w) + μ̄u w with w = ε̇s/(ε̇s + ε̇s*), is linear in (μ̄l, μ̄u) once ε̇s* is
fixed, and Eq 2.9, β = β* x e^{1−x} with x = εs/εs*, is linear in β* once εs* is fixed.  Each
fit therefore searches its one nonlinear parameter on a log grid refined by golden section, with
the linear ones solved exactly at every trial (variable projection).  Any parameter can be fixed.
Standard errors come from the Jacobian at the optimum, σ² (JᵀJ)⁻¹ with σ² = SSE/(n − p).
"""
from __future__ import annotations

import math

import numpy as np

from ...errors import ParameterError, require
from ...material.evolution import PeakDilatancy, ResidualFriction

RESIDUAL_PARAMS = ("mu_l", "mu_u", "rate_star")
DILATANCY_PARAMS = ("beta_star", "eps_star")
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def _linear_fit(y, columns, offset):
    """Coefficients c minimising |y − offset − Σ c_k columns_k|² and the residual vector."""
    rhs = y - offset
    if not columns:
        return np.zeros(0), rhs
    a = np.column_stack(columns)
    c = np.linalg.lstsq(a, rhs, rcond=None)[0]
    return c, rhs - a @ c


def profile_search(sse, lo, hi, name, n_grid=241, tol=1e-12):
    """argmin over q in [10^lo, 10^hi] of sse(q), searched in log10 q; refuses an edge minimum."""
    grid = np.linspace(lo, hi, n_grid)
    values = np.array([sse(10.0**g) for g in grid])
    k = int(np.argmin(values))
    if k in (0, n_grid - 1):
        raise ParameterError(f"{name}: the least-squares minimum lies at the edge of the search "
                             f"range [{10**lo:.3g}, {10**hi:.3g}] ({10**grid[k]:.3g}); the data do "
                             f"not determine {name} (fix it with --fix {name}=VALUE or add data)")
    a, b = grid[k - 1], grid[k + 1]
    c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    fc, fd = sse(10.0**c), sse(10.0**d)
    while b - a > tol:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = sse(10.0**c)
        else:
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = sse(10.0**d)
    return 10.0 ** (0.5 * (a + b))


def _nonlinear(solve, name, fix, lo, hi):
    """The fixed value of the nonlinear parameter `name`, else the q in [10^lo, 10^hi] whose
    linear sub-fit solve(q) -> (coefficients, residuals) has the least squared residual."""
    if name in fix:
        return fix[name]
    return profile_search(lambda q: float(np.sum(solve(q)[1] ** 2)), lo, hi, name)


def _check_fix(fix, names):
    unknown = set(fix) - set(names)
    require("fixed parameters", sorted(unknown), not unknown, f"names among {list(names)}")


def _std_errors(jac_columns, residuals, free):
    n, p = len(residuals), len(free)
    if p == 0 or n <= p:
        return {k: None for k in free}
    j = np.column_stack(jac_columns)
    s2 = float(residuals @ residuals) / (n - p)
    cov = s2 * np.linalg.inv(j.T @ j)
    return {k: float(math.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(free)}


def fit_residual_friction(rates, mu_bar, fix=None):
    """Fit Eq 2.10 to residual stress ratios `mu_bar` [-] at shear rates `rates` [1/s].

    Returns a dict with the parameters, which were free, residuals, rms and standard errors."""
    rates, mu_bar = np.asarray(rates, float), np.asarray(mu_bar, float)
    fix = dict(fix or {})
    _check_fix(fix, RESIDUAL_PARAMS)
    require("residual rates", list(rates), len(rates) >= 1 and bool(np.all(rates > 0)),
            "at least one rate, all > 0")
    free = [k for k in RESIDUAL_PARAMS if k not in fix]
    require("free parameters of Eq 2.10", free, len(free) <= len(rates),
            f"at most {len(rates)} (one per residual point); fix others with --fix NAME=VALUE")
    lin = [k for k in ("mu_l", "mu_u") if k not in fix]

    def solve(r_star):
        w = rates / (rates + r_star)
        cols = {"mu_l": 1.0 - w, "mu_u": w}
        offset = sum((fix[k] * cols[k] for k in ("mu_l", "mu_u") if k in fix), np.zeros_like(rates))
        c, res = _linear_fit(mu_bar, [cols[k] for k in lin], offset)
        return dict(zip(lin, c)), res

    r_star = _nonlinear(solve, "rate_star", fix, math.log10(rates.min()) - 4,
                        math.log10(rates.max()) + 4)
    coef, res = solve(r_star)
    p = {**{k: fix[k] for k in fix}, **coef, "rate_star": r_star}
    law = ResidualFriction(float(p["mu_l"]), float(p["mu_u"]), float(p["rate_star"]))  # validates
    d = rates + law.rate_star
    jac = {"mu_l": law.rate_star / d, "mu_u": rates / d,
           "rate_star": -(law.mu_u - law.mu_l) * rates / d**2}
    out = {"params": {k: float(p[k]) for k in RESIDUAL_PARAMS}, "free": free, "fixed": sorted(fix),
           "rates": rates.tolist(), "mu_bar": mu_bar.tolist(), "model": law(rates)[0].tolist(),
           "residuals": (mu_bar - law(rates)[0]).tolist(), "rms": float(np.sqrt(np.mean(res**2))),
           "std_errors": _std_errors([jac[k] for k in free], res, free)}
    if "mu_l" in fix and "mu_u" in fix:
        # with both bounds fixed each point alone gives ε̇s* = ε̇s (μ̄u − μ̄)/(μ̄ − μ̄l)
        out["point_rate_star"] = (rates * (law.mu_u - mu_bar) / (mu_bar - law.mu_l)).tolist()
    return out


def residual_report(rates, mu_bar, params):
    """Model values and residuals of given Eq 2.10 parameters (e.g. the published ones)."""
    law = ResidualFriction(float(params["mu_l"]), float(params["mu_u"]), float(params["rate_star"]))
    model = law(np.asarray(rates, float))[0]
    res = np.asarray(mu_bar, float) - model
    return {"params": {k: float(params[k]) for k in RESIDUAL_PARAMS}, "model": model.tolist(),
            "residuals": res.tolist(), "rms": float(np.sqrt(np.mean(res**2)))}


def dilatancy_samples(eps_s, eps_v):
    """β = dεv/dεs (Eq 2.6) by second-order finite differences on the (possibly uneven) εs grid."""
    eps_s, eps_v = np.asarray(eps_s, float), np.asarray(eps_v, float)
    require("curve eps_s", f"{len(eps_s)} values", len(eps_s) >= 3 and len(eps_s) == len(eps_v),
            "at least 3 values, as many as eps_v")
    require("curve eps_s", "not strictly increasing", bool(np.all(np.diff(eps_s) > 0)),
            "strictly increasing")
    return np.gradient(eps_v, eps_s, edge_order=2)


def _eq29_shape(eps_s, eps_star, method):
    x = eps_s / eps_star
    if method == "slope":  # β / β*
        return x * np.exp(1.0 - x)
    # εv / β* = ∫0^εs x' e^{1−x'} dεs' = εs* e [1 − (1 + x) e^{−x}]
    return eps_star * math.e * (1.0 - (1.0 + x) * np.exp(-x))


def fit_dilatancy(curves, fix=None, method="slope"):
    """Fit Eq 2.9 to εv–εs curves [(eps_s, eps_v), ...] (εv > 0 dilation).

    method "slope" (the paper's §3.1): β = dεv/dεs by finite differences, then fit Eq 2.9 to β;
    "integral": fit the integrated Eq 2.6 with Eq 2.9 to εv directly (no differentiation)."""
    fix = dict(fix or {})
    _check_fix(fix, DILATANCY_PARAMS)
    require("dilatancy method", method, method in ("slope", "integral"), "'slope' or 'integral'")
    require("dilatancy curves", len(curves), len(curves) >= 1, "at least one eps_v-eps_s curve")
    es = np.concatenate([np.asarray(c[0], float) for c in curves])
    if method == "slope":
        y = np.concatenate([dilatancy_samples(*c) for c in curves])
    else:
        y = np.concatenate([np.asarray(c[1], float) for c in curves])
    free = [k for k in DILATANCY_PARAMS if k not in fix]
    require("free parameters of Eq 2.9", free, len(free) < len(y),
            f"fewer than the {len(y)} samples")

    def solve(eps_star):
        shape = _eq29_shape(es, eps_star, method)
        if "beta_star" in fix:
            return fix["beta_star"], y - fix["beta_star"] * shape
        c, res = _linear_fit(y, [shape], np.zeros_like(y))
        return float(c[0]), res

    eps_star = _nonlinear(solve, "eps_star", fix, math.log10(es[es > 0].min()) - 1,
                          math.log10(es.max()) + 1)
    beta_star, res = solve(eps_star)
    law = PeakDilatancy(float(beta_star), float(eps_star))  # validates
    shape = _eq29_shape(es, eps_star, method)
    x = es / eps_star
    if method == "slope":
        d_eps = -beta_star * x * (1.0 - x) * np.exp(1.0 - x) / eps_star
    else:
        d_eps = beta_star * math.e * (1.0 - (1.0 + x + x * x) * np.exp(-x))
    jac = {"beta_star": shape, "eps_star": d_eps}
    return {"params": {"beta_star": law.beta_star, "eps_star": law.eps_star}, "free": free,
            "fixed": sorted(fix), "method": method, "n_samples": int(len(y)),
            "rms": float(np.sqrt(np.mean(res**2))),
            "std_errors": _std_errors([jac[k] for k in free], res, free)}
