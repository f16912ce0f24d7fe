"""IMPL-EX integration of the granular cone (Oliver, Huespe & Cante 2008, CMAME 197: 1865):
the global equations see an explicit stress, the state advances by the implicit return map.

Within a step the plastic multiplier is extrapolated from the last one, Δλ̃ = ε̇s,n Δt (the
committed rate times this step's dt), and every point keeps last step's regime:

    elastic last step   σ̃ = σtr,                               dσ̃/dε = C
    flowing last step   s̃ = str (1 − θ), p̃ = ptr − K β(εs,n + Δλ̃) Δλ̃,  θ = 3GΔλ̃/qtr,
                        dσ̃/dε = C − 2Gθ (I_dev − n̂⊗n̂)         (symmetric, positive definite)
    θ >= 1 or p̃ >= 0    σ̃ = 0 (the apex), degenerate

So the tangent never softens and no point switches regime inside a step: the global Newton
solves a well-posed, nearly linear problem (only n̂ of the trial stress is nonlinear) even
where the implicit tangent has lost ellipticity.  At commit the backward-Euler return map
(`return_map`) at the converged strain gives the state (stress, εs, εv, rate), so the
state stays on the cone; the explicit stress has a first-order error in dt that does not
accumulate (the next step starts from the implicit state).  `fields` and the material tangent
(for the acoustic analysis) are the implicit ones; `implex_gap` per point is
‖σ̃ − σ‖ / ‖σ‖, the scheme's error indicator.

An experiment (`implex.py` runs the scene with it), not part of the plugin: README "Solver
variants" has the measured cost and error against the backward-Euler default.
"""
from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from fenics_granular.material.law import Law, LawState
from fenics_granular.material.tensors import SQRT32, dev_projector, elastic_matrix, identity

if TYPE_CHECKING:
    from fenics_granular.material.granular import GranularLaw
    from fenics_granular.material.return_map import Update


class ImplexState(LawState):
    """A `LawState` that commits the implicit part of an `ImplexResponse`."""

    def commit(self, response) -> None:
        super().commit(getattr(response, "implicit", response))


class ImplexResponse:
    """Explicit stress and tangent of one evaluation; `implicit` (the law's own return map at
    the same strain, from the same committed state) is computed on first access."""

    def __init__(self, law, strain, state, dt, stress, tangent, apex):
        self._law, self._state, self._dt = law, state, dt
        self.strain, self.stress, self.tangent, self.degenerate = strain, stress, tangent, apex
        self.failed = 0

    @cached_property
    def implicit(self) -> Update:
        return self._law.evaluate(self.strain, self._state, self._dt)

    def __getattr__(self, name):          # history and fields: the implicit ones
        if name.startswith("_") or name == "implicit":
            raise AttributeError(name)
        return getattr(self.implicit, name)


class Implex(Law):
    """`law` (a `material.granular.GranularLaw`) integrated by IMPL-EX (module docstring)."""

    def __init__(self, law: GranularLaw) -> None:
        self.base = law
        self.ncomp, self.history = law.ncomp, law.history
        self.K, self.G, self.beta_law = law.K, law.G, law.beta_law

    def __repr__(self) -> str:
        return f"Implex({self.base!r})"

    def elastic_tangent(self, ncomp: int) -> np.ndarray:
        return self.base.elastic_tangent(ncomp)

    def initial_state(self, n, ncomp, stress=None) -> ImplexState:
        base = self.base.initial_state(n, ncomp, stress)
        return ImplexState(**base.arrays())

    def evaluate(self, strain, state, dt, guess=None) -> ImplexResponse:
        """The explicit response at `strain` (N, nc) from `state` over `dt` [s]; `guess` unused
        (nothing is iterated)."""
        strain = np.asarray(strain, dtype=float)
        n, nc = strain.shape
        K, G = self.K, self.G
        C = elastic_matrix(K, G, nc)
        sig = state.stress + (strain - state.strain) @ C.T
        one = identity(nc)
        p_tr = sig[:, :3].mean(axis=1)
        s_tr = sig - p_tr[:, None] * one
        q_tr = SQRT32 * np.sqrt(np.einsum("ij,ij->i", s_tr, s_tr))
        dl = state.rate * dt
        flow = dl > 0
        theta = np.zeros(n)
        theta[flow] = 3.0 * G * dl[flow] / np.maximum(q_tr[flow], 1e-300)
        p = p_tr - K * self.beta_law(state.eps_s + dl)[0] * dl
        # θ clamped at 1 (s̃ = 0): the stress stays continuous in the strain, so no point
        # switches branch inside a step; its shear stiffness is then zero (degenerate)
        apex = theta >= 1.0
        theta = np.minimum(theta, 1.0)
        stress = s_tr * (1.0 - theta)[:, None] + p[:, None] * one
        nhat = s_tr / np.maximum(np.sqrt(np.einsum("ij,ij->i", s_tr, s_tr)), 1e-300)[:, None]
        soft = dev_projector(nc)[None] - nhat[:, :, None] * nhat[:, None, :]
        tangent = C[None] - (2.0 * G * theta)[:, None, None] * soft
        tangent[apex] = C[None] - 2.0 * G * dev_projector(nc)[None]
        return ImplexResponse(self.base, strain, state, dt, stress, tangent, apex)

    def fields(self, response: ImplexResponse) -> dict[str, np.ndarray]:
        """The law's fields of the implicit state, and implex_gap = ‖σ̃ − σ‖/‖σ‖ per point."""
        implicit = response.implicit
        gap = np.linalg.norm(response.stress - implicit.stress, axis=1)
        scale = np.maximum(np.linalg.norm(implicit.stress, axis=1), 1e-300)
        return {**self.base.fields(implicit), "implex_gap": gap / scale}

    def degenerate(self, response: ImplexResponse) -> np.ndarray:
        return response.degenerate

    def material_tangent(self, response: ImplexResponse) -> np.ndarray:
        """The implicit (backward-Euler consistent) tangent: what the acoustic analysis reads."""
        return response.implicit.tangent
