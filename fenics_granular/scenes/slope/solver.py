"""Time stepping of the infinite slope layer (§4.1, Eq 4.1): geometry, two schemes, their bounds.

Geometry.  z is the height above the no-slip base (node 0, v = 0); the free surface is z = H.
Nodes j = 0..N sit at z_j = j h, h = H/N; edge e (cell) joins nodes e and e+1 and carries the
shear stress τ_e, the shear rate γ̇_e = (v_{e+1} − v_e)/h and the accumulated shear strain
εs_e.  Normal stress σn_e = ρ g cosθ (H − z_{e+½}) (compression counted positive here).

How μ enters (one reading throughout): μ is the stress ratio τ/σn of the paper's Eq 4.2, so a
flowing cell carries τ = σn μ(εs, ε̇s) sign(γ̇) with ε̇s = |γ̇| = |∂v/∂z| and εs = ∫ε̇s dt,
and steady flow needs μ̄(ε̇s) = tan θ.  (With the 3D invariants of §2, q/p = √3 τ/σn and
ε̇s = γ̇/√3 for simple shear; that reading is not used here.)  A cell whose driving stress stays
within σn (β + μ̄l) does not shear: the solid-like state is rigid.

Schemes.
* `ImplicitScheme` ("implicit", the default): lumped-mass momentum balance per node,
  m_j (v_j^{n+1} − v_j^n)/Δt = m_j g sinθ + τ_j − τ_{j−1}, with the friction law implicit in
  the rate (backward Euler) and β taken at εs^n.  The step is the minimiser of a strictly
  convex function of the edge stresses (the dual of the velocity problem), solved by damped
  Newton with a tridiagonal Hessian, so rigid (stuck) cells need no regularisation.  For the
  rate-independent law the edge stress is capped and the step is a box-constrained QP solved by
  a primal–dual active set.
* `PaperScheme` ("paper"): the paper's Eq 4.2 applied node by node,
  Δv = Δt g cosθ (tanθ − μ)/(1 + μβ), μ from the cell below the node; friction can stop
  relative slip but not reverse it (v_{j} >= v_{j−1}).  It drops the (H − z) ∂μ/∂z term of the
  depth-resolved balance, so its transients differ while its steady state is the same.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import require, require_positive
from ...material.evolution import ConstantFriction, NoDilatancy, PeakDilatancy, TableDilatancy


@dataclass(frozen=True)
class Layer:
    """Inclination `angle_deg` [°], height `H` [m], `n_z` cells, bulk density `rho` [kg/m³],
    gravity `g` [m/s²]."""

    angle_deg: float
    H: float
    n_z: int
    rho: float
    g: float

    def __post_init__(self):
        require("angle_deg", self.angle_deg, 0.0 <= self.angle_deg < 90.0, "in [0, 90)")
        for name in ("H", "rho", "g"):
            require_positive(name, getattr(self, name))
        require("n_z", self.n_z, isinstance(self.n_z, int) and self.n_z >= 2, "an integer >= 2")

    @property
    def theta(self):
        return math.radians(self.angle_deg)

    @property
    def h(self):
        return self.H / self.n_z

    @property
    def z(self):
        """Node heights above the base [m], z_0 = 0 … z_N = H."""
        return np.linspace(0.0, self.H, self.n_z + 1)

    @property
    def sigma_n(self):
        """Normal stress at the cell mid-heights [Pa] (overburden, compression positive)."""
        return self.rho * self.g * math.cos(self.theta) * (self.H - (self.z[:-1] + 0.5 * self.h))

    @property
    def mass(self):
        """Lumped mass per unit area of the free nodes 1..N [kg/m²] (half a cell at the top)."""
        m = np.full(self.n_z, self.rho * self.h)
        m[-1] *= 0.5
        return m


@dataclass
class LayerState:
    """Velocities `v` at nodes 0..N [m/s]; per cell: `eps_s` [-], `rate` ε̇s [1/s], `mu` = τ/σn,
    `beta`; `tau` [Pa] (the implicit scheme's edge stresses, the warm start of its next step)."""

    t: float
    v: np.ndarray
    eps_s: np.ndarray
    rate: np.ndarray
    mu: np.ndarray
    beta: np.ndarray
    tau: np.ndarray
    iterations: int = 0

    @classmethod
    def at_rest(cls, layer):
        n = layer.n_z
        z = np.zeros(n)
        return cls(0.0, np.zeros(n + 1), z.copy(), z.copy(), z.copy(), z.copy(), z.copy())


def max_hardening_slope(beta_law):
    """max over εs of dβ/dεs [-]: the stiffest 'spring' the explicit β term can make."""
    if isinstance(beta_law, PeakDilatancy):
        return beta_law.beta_star * math.e / beta_law.eps_star  # at εs = 0
    if isinstance(beta_law, TableDilatancy):
        return max(0.0, float(np.max(np.diff(beta_law.beta) / np.diff(beta_law.eps_s))))
    if isinstance(beta_law, NoDilatancy):
        return 0.0
    raise TypeError(f"unknown dilatancy law {type(beta_law).__name__}")


def max_rate_slope(mu_bar_law):
    """max over ε̇s of dμ̄/dε̇s [s]: (μ̄u − μ̄l)/ε̇s* at ε̇s = 0 for Eq 2.10, 0 if
    rate-independent."""
    return float(mu_bar_law(0.0)[1])


def _thomas(lower, diag, upper, rhs):
    """Solve a tridiagonal system (lower[i] = A[i+1, i], upper[i] = A[i, i+1]); Python floats,
    because for the few dozen unknowns here numpy's per-element overhead dominates."""
    a, b, c, d = lower.tolist(), diag.tolist(), upper.tolist(), rhs.tolist()
    n = len(b)
    cp, dp = [0.0] * n, [0.0] * n
    cp[0] = c[0] / b[0] if n > 1 else 0.0
    dp[0] = d[0] / b[0]
    for i in range(1, n):
        den = b[i] - a[i - 1] * cp[i - 1]
        cp[i] = c[i] / den if i < n - 1 else 0.0
        dp[i] = (d[i] - a[i - 1] * dp[i - 1]) / den
    for i in range(n - 2, -1, -1):
        dp[i] -= cp[i] * dp[i + 1]
    return np.array(dp)


class ImplicitScheme:
    """Depth-resolved backward Euler in the rate with explicit β (see the module docstring).

    Stability: the rate term is implicit, hence unconditionally stable; the only explicit
    coupling is β(εs^n), which during hardening acts as a shear spring of stiffness
    σn dβ/dεs per unit strain.  Treated explicitly (u^{n+1} = u^n + Δt v^{n+1}) that is the
    symplectic Euler scheme, stable iff Δt² λmax(M⁻¹K) < 4 with K the lumped stiffness of
    σn max(dβ/dεs); the implicit viscous term only adds damping.  Hence
    Δt <= 2/√λmax ≈ h/√(g cosθ H max dβ/dεs) (a CFL condition on the dilatancy wave speed).
    It is sharp without viscous damping (rate-independent model, checked in the tests) and
    conservative with it; without dilatancy there is no bound (accuracy sets Δt)."""

    name = "implicit"

    def __init__(self, layer, beta_law, mu_bar_law, tol=1e-12, maxiter=60):
        self.layer, self.beta_law, self.mu_bar_law = layer, beta_law, mu_bar_law
        self.tol, self.maxiter = tol, maxiter
        self.rate_independent = isinstance(mu_bar_law, ConstantFriction)
        self._sn = layer.sigma_n
        self._m = layer.mass
        self._f = self._m * layer.g * math.sin(layer.theta)

    def dt_bound(self):
        slope = max_hardening_slope(self.beta_law)
        if slope == 0.0:
            return math.inf
        k = self._sn * slope / self.layer.h  # edge stiffness [Pa/m]
        n = len(k)
        stiff = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
        s = 1.0 / np.sqrt(self._m)
        lam = np.linalg.eigvalsh(s[:, None] * stiff * s[None, :]).max() if n else 0.0
        return 2.0 / math.sqrt(lam)

    # --- the dual problem in the edge stresses τ --------------------------------------------
    def _velocities(self, tau, v_old, dt):
        up = np.append(tau[1:], 0.0)  # edge above node j = 1..N (none above the surface)
        return v_old[1:] + dt / self._m * (self._f + up - tau)

    def _slips(self, tau, v_old, dt):
        v = self._velocities(tau, v_old, dt)
        return np.diff(np.concatenate(([0.0], v)))  # δ_e = v_{e+1} − v_e

    def _hessian_bands(self, dt):
        inv_m = dt / self._m
        diag = inv_m + np.concatenate(([0.0], inv_m[:-1]))
        off = -inv_m[:-1]
        return off, diag, off

    def _evaluate(self, tau, beta, v_old, dt):
        """Dual gradient ∂Ψ/∂τ_e = h ε̇s(τ_e) − (v_{e+1} − v_e) [m/s], h dε̇s/dτ, the dual merit
        Ψ = h Σ ∫0^|τ| ε̇s dτ' + Σ m v²/(2Δt) (strictly convex in τ) and the rates ε̇s."""
        law = self.mu_bar_law
        sn = self._sn
        jump = law.mu_u - law.mu_l
        s = np.maximum(np.abs(tau) / sn - beta - law.mu_l, 0.0)  # μ̄ − μ̄l; 0 in stuck cells
        rate = law.inverse(law.mu_l + s)
        drate = np.where(s > 0.0, 1.0 / (sn * law(rate)[1]), 0.0)
        # ∫0^|τ| ε̇s dτ' in closed form for Eq 2.10: σn ε̇s* (−s − Δμ ln(1 − s/Δμ))
        pot = sn * law.rate_star * (-s - jump * np.log1p(-s / jump))
        v = self._velocities(tau, v_old, dt)
        h = self.layer.h
        rate = np.copysign(rate, tau)
        merit = h * pot.sum() + 0.5 / dt * np.dot(self._m, v * v)
        return h * rate - np.diff(np.concatenate((_ZERO, v))), h * drate, merit, rate

    def _solve_rate_dependent(self, tau, beta, v_old, dt):
        cap = self._sn * (beta + self.mu_bar_law.mu_u)  # μ̄ < μ̄u: the rate law's domain
        tau = np.clip(tau, -0.999 * cap, 0.999 * cap)
        lower, diag0, upper = self._hessian_bands(dt)
        scale = abs(self._f).max() * dt / self._m.min() + np.abs(v_old).max()
        grad, hdrate, merit, rate = self._evaluate(tau, beta, v_old, dt)
        for it in range(1, self.maxiter + 1):
            gmax = np.abs(grad).max()
            if gmax <= self.tol * scale:
                return tau, rate, it
            step = -_thomas(lower, diag0 + hdrate, upper, grad)
            # stay inside |τ| < cap; accept a step that halves |grad| (the quadratic tail, where
            # the merit is flat to round-off) or passes Armijo on the convex merit; else backtrack
            headroom = np.where(step != 0,
                                (np.sign(step) * cap - tau) / np.where(step != 0, step, 1), np.inf)
            alpha = min(1.0, 0.99 * headroom.min())
            slope = np.dot(grad, step)
            while True:
                trial = tau + alpha * step
                out = self._evaluate(trial, beta, v_old, dt)
                if (np.abs(out[0]).max() <= 0.5 * gmax or out[2] <= merit + 1e-4 * alpha * slope
                        or alpha < 1e-10):
                    break
                alpha *= 0.5
            tau = trial
            grad, hdrate, merit, rate = out
        raise RuntimeError(f"slope implicit step: Newton did not converge in {self.maxiter} "
                           f"iterations (|grad| = {np.abs(grad).max():.3g} m/s)")

    def _solve_rate_independent(self, tau, beta, v_old, dt):
        """Box-constrained QP |τ_e| <= σn (β + μ̄l): active set of sliding edges.

        The dual is ½τᵀAτ − bᵀτ with A = tridiag (an M-matrix) and b the slips at τ = 0; an
        edge at its cap slides with slip δ_e = b_e − (Aτ)_e of the stress's sign.  Edges enter
        when their stress exceeds the cap and leave when their slip would reverse; the round-off
        margins stop the exactly degenerate case (a rigid block at its cap, zero slip) cycling."""
        cap = self._sn * (beta + self.mu_bar_law.mu_l)
        lower, diag, upper = self._hessian_bands(dt)
        b = self._slips(np.zeros_like(tau), v_old, dt)
        slip_tol = 1e-13 * (abs(self._f).max() * dt / self._m.min() + np.abs(v_old).max())
        active = np.sign(tau) * (np.abs(tau) >= cap)
        for it in range(1, 4 * len(tau) + 2):
            tau = np.where(active != 0, active * cap, tau)
            free = np.flatnonzero(active == 0)
            if len(free):
                rhs = b - _tridiag_mul(lower, diag, upper, np.where(active != 0, tau, 0.0))
                tau = tau.copy()
                tau[free] = _thomas(_band(lower, free), diag[free], _band(upper, free), rhs[free])
            slip = b - _tridiag_mul(lower, diag, upper, tau)
            keep = (active != 0) & (active * slip >= -slip_tol)
            enter = (active == 0) & (np.abs(tau) > cap * (1.0 + 1e-12))
            new = np.where(keep, active, 0.0) + np.where(enter, np.sign(tau), 0.0)
            if np.array_equal(new, active):
                rate = np.where(active != 0, np.maximum(active * slip, 0.0) * active, 0.0)
                return tau, rate / self.layer.h, it
            active = new
        raise RuntimeError("slope implicit step: active set did not settle")

    def next_state(self, state, dt):
        """The layer's state after one step of `dt` [s] from `state`."""
        beta = self.beta_law(state.eps_s)[0]
        if self.rate_independent:
            tau, rate, its = self._solve_rate_independent(state.tau, beta, state.v, dt)
        else:
            tau, rate, its = self._solve_rate_dependent(state.tau, beta, state.v, dt)
        # velocities from the rates, so stuck cells are exactly rigid
        v = np.concatenate(([0.0], np.cumsum(rate * self.layer.h)))
        mu = beta + self.mu_bar_law(np.abs(rate))[0]
        return LayerState(state.t + dt, v, state.eps_s + dt * np.abs(rate), rate, mu, beta, tau,
                          its)

    def initial(self):
        s = LayerState.at_rest(self.layer)
        s.tau = self._sn * math.tan(self.layer.theta)  # static overburden shear
        return s


def _tridiag_mul(lower, diag, upper, x):
    y = diag * x
    y[:-1] += upper * x[1:]
    y[1:] += lower * x[:-1]
    return y


def _band(band, idx):
    """Off-diagonal entries of the tridiagonal matrix restricted to rows/cols `idx`."""
    if len(idx) < 2:
        return np.zeros(0)
    a, b = idx[:-1], idx[1:]
    full = np.zeros(len(idx) - 1)
    adjacent = b == a + 1
    full[adjacent] = band[a[adjacent]]
    return full


class PaperScheme:
    """The paper's Eq 4.2 node by node (explicit Euler), see the module docstring.

    Stability: linearised, the rate of the cell below node j obeys the upwind update
    δε̇_j ← δε̇_j − b (δε̇_j − δε̇_{j−1}), b = Δt g cosθ (dμ̄/dε̇s)/(h (1 + μβ)): monotone for
    b <= 1, linearly stable for b < 2.  The enforced bound is b <= 1 at the steepest point of
    Eq 2.10 (ε̇s = 0, 1 + μβ >= 1): Δt <= h/(g cosθ (μ̄u − μ̄l)/ε̇s*); the b < 2 limit at the steady
    rate is checked in the tests.  No rate term (rate-independent model): no bound from it."""

    name = "paper"

    def __init__(self, layer, beta_law, mu_bar_law):
        self.layer, self.beta_law, self.mu_bar_law = layer, beta_law, mu_bar_law
        self._gc = layer.g * math.cos(layer.theta)

    def dt_bound(self):
        slope = max_rate_slope(self.mu_bar_law)
        return math.inf if slope == 0.0 else self.layer.h / (self._gc * slope)

    def next_state(self, state, dt):
        """The layer's state after one step of `dt` [s] from `state` (Eq 4.2)."""
        beta = self.beta_law(state.eps_s)[0]
        mu = beta + self.mu_bar_law(state.rate)[0]
        trial = state.v[1:] + dt * self._gc * (math.tan(self.layer.theta) - mu) / (1.0 + mu * beta)
        v = np.maximum.accumulate(np.concatenate(([0.0], trial)))  # no reversed slip
        rate = np.diff(v) / self.layer.h
        return LayerState(state.t + dt, v, state.eps_s + dt * rate, rate, mu, beta, state.tau, 1)

    def initial(self):
        return LayerState.at_rest(self.layer)


_ZERO = np.zeros(1)
SCHEMES = {"implicit": ImplicitScheme, "paper": PaperScheme}
