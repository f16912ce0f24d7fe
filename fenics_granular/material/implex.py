"""IMPL-EX integration of the granular cone (Oliver, Huespe & Cante 2008, CMAME 197: 1865):
the global equations see an explicit stress, the state advances by the implicit return map::

    law = Implex(material.law)          # any GranularLaw; PlasticityProblem(V, law, ...)

Within a step the plastic multiplier is extrapolated from the last one, Δλ̃ = Δλn·s, with s
the ratio of this step's boundary-data increment to the last one (`follow_loading`, which
`PlasticityProblem.solve` calls), or dt/dt_n where the data do not say (a hold, a first step);
every point keeps last step's regime::

    elastic last step   σ̃ = σtr,                               dσ̃/dε = C
    flowing last step   s̃ = str (1 − θ), p̃ = ptr − K β(εs,n + Δλ̃) Δλ̃,  θ = min(3GΔλ̃/qtr, 1),
                        dσ̃/dε = C − 2Gθ (I_dev − n̂⊗n̂)         (symmetric, positive definite)

(θ = 1: s̃ = 0, no shear stiffness; such points are `degenerate`).  So the Jacobian never
softens and no point switches regime inside a step: Newton solves a well-posed, nearly linear
problem (only n̂ of the trial stress is nonlinear) where the implicit tangent has lost
ellipticity.  At commit the backward-Euler return map at the converged strain gives the state
(stress, εs, εv, rate), which stays on the cone; the equilibrium of the next step starts from
it, so the explicit stress's error, first order in the step, does not accumulate.

Where it pays: collapse loads of the non-associative cone (docs/limit_loads.md: no failed step
where backward Euler's Newton cannot settle; in steady flow the extrapolation is exact, so the
plateau is backward Euler's).  Where it does not: the onset of a band, which it delays by steps
(docs/benchmarks.md: the plane-strain peak +5 % at the nominal step), so the scenes keep backward
Euler.  `fields` and `material_tangent` (for the acoustic analysis) are the implicit ones, and
`implex_gap` per point is ‖σ̃ − σ‖/‖σ‖, the scheme's error indicator.
"""
from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError, require
from .law import Law, LawState, Response
from .tensors import SQRT32, dev_projector, deviator, elastic_matrix, identity, mean, norm

if TYPE_CHECKING:
    from .granular import GranularLaw


class ImplexState(LawState):
    """A `LawState` that commits the implicit part of an `ImplexResponse`."""

    def commit(self, response) -> None:
        """Take the backward-Euler state of the step (the response's implicit update), not the
        explicit one."""
        super().commit(getattr(response, "implicit", response))


class ImplexResponse(Response):
    """A `Response` with the explicit stress and tangent of one evaluation; `implicit` (the
    law's own return map at the same strain, from the same committed state) is computed on
    first access, and the history and fields are its."""

    _coupling = None                       # a local law: no nonlocal coupling blocks

    def __init__(self, law, strain, state, dt, stress, tangent, apex):
        self._law, self._state, self._dt = law, state, dt
        self.strain, self.stress, self.tangent, self.degenerate = strain, stress, tangent, apex

    @cached_property
    def implicit(self) -> Response:
        """The backward-Euler return map at this strain from the committed state (computed once)."""
        return self._law.evaluate(self.strain, self._state, self._dt)

    @property
    def failed(self) -> int:
        """Points whose implicit return map did not converge: a step must not be committed
        with them, so the problem asks at every evaluation (the map then is the one commit
        takes; its tangent stays unbuilt)."""
        return self.implicit.failed

    def __getattr__(self, name):          # history and fields: the implicit ones
        if name.startswith("_") or name == "implicit":
            raise AttributeError(name)
        return getattr(self.implicit, name)


class Implex(Law):
    """`law` (a `material.granular.GranularLaw`) integrated by IMPL-EX (module docstring)."""

    def __init__(self, law: GranularLaw) -> None:
        cone = all(hasattr(law, a) for a in ("K", "G", "beta_law"))
        if not cone or {"eps_s", "rate"} - set(law.history):
            raise ParameterError(f"law = {law!r} is not allowed for Implex; expected a granular "
                                 "cone law (material.granular: K, G, beta_law and the history "
                                 "eps_s, rate)")
        self.base = law
        self.ncomp, self.history = law.ncomp, law.history
        self.K, self.G, self.beta_law = law.K, law.G, law.beta_law
        self.scale = 1.0          # Δλ̃ = ε̇s,n Δt · scale (`follow_loading`)

    def __repr__(self) -> str:
        return f"Implex({self.base!r})"

    def elastic_tangent(self, ncomp: int) -> np.ndarray:
        """The base law's elastic Mandel matrix (ncomp, ncomp) [Pa]."""
        return self.base.elastic_tangent(ncomp)

    def follow_loading(self, ratio: float | None, dt: float, last_dt: float) -> None:
        """Extrapolate this step's Δλ by `ratio` (boundary-data increment over the last one),
        or by dt/last_dt where `ratio` is None or 0 (no data change to follow: the material's
        own time goes on)."""
        self.scale = ratio * last_dt / dt if ratio else 1.0

    def initial_state(self, n, ncomp, stress=None) -> ImplexState:
        """The base law's initial state of n points (stress: a Mandel row [Pa] or None), as an
        `ImplexState`."""
        base = self.base.initial_state(n, ncomp, stress)
        return ImplexState(**base.arrays())

    def evaluate(self, strain, state, dt, guess=None) -> ImplexResponse:
        """The explicit response at `strain` (N, nc) from `state` over `dt` [s]; `guess` unused
        (nothing is iterated)."""
        strain = np.asarray(strain, dtype=float)
        require("dt", dt, np.isfinite(dt) and dt > 0, "> 0 (s)")
        if not np.isfinite(strain).all():
            raise ParameterError("strain is not finite; expected finite numbers")
        n, nc = strain.shape
        K, G = self.K, self.G
        C = elastic_matrix(K, G, nc)
        sig = state.stress + (strain - state.strain) @ C.T
        p_tr, s_tr = mean(sig), deviator(sig)
        size = norm(s_tr)                                   # ‖dev σtr‖; q_tr = √(3/2)‖dev σtr‖
        q_tr = SQRT32 * size
        dl = state.rate * dt * self.scale
        flow = dl > 0
        theta = np.zeros(n)
        theta[flow] = 3.0 * G * dl[flow] / np.maximum(q_tr[flow], 1e-300)
        p = p_tr - K * self.beta_law(state.eps_s + dl)[0] * dl
        # θ clamped at 1 (s̃ = 0): the stress stays continuous in the strain, so no point
        # switches branch inside a step; its shear stiffness is then zero (degenerate)
        apex = theta >= 1.0
        theta = np.minimum(theta, 1.0)
        stress = s_tr * (1.0 - theta)[:, None] + p[:, None] * identity(nc)
        nhat = s_tr / np.maximum(size, 1e-300)[:, None]
        dev = dev_projector(nc)
        soft = dev[None] - nhat[:, :, None] * nhat[:, None, :]
        tangent = C[None] - (2.0 * G * theta)[:, None, None] * soft
        tangent[apex] = C - 2.0 * G * dev
        return ImplexResponse(self.base, strain, state, dt, stress, tangent, apex)

    def fields(self, response: ImplexResponse) -> dict[str, np.ndarray]:
        """The law's fields of the implicit state, and implex_gap = ‖σ̃ − σ‖/‖σ‖ per point."""
        implicit = response.implicit
        gap = np.linalg.norm(response.stress - implicit.stress, axis=1)
        scale = np.maximum(np.linalg.norm(implicit.stress, axis=1), 1e-300)
        return {**self.base.fields(implicit), "implex_gap": gap / scale}

    def degenerate(self, response: ImplexResponse) -> np.ndarray:
        """Points without shear stiffness in the explicit stress (θ = 1, e.g. at the apex): bool
        (N,)."""
        return response.degenerate

    def material_tangent(self, response: ImplexResponse) -> np.ndarray:
        """The implicit (backward-Euler consistent) tangent: what the acoustic analysis reads."""
        return response.implicit.tangent
