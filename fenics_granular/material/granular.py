"""The paper's granular cone as a `Law`, one class per model variant (§2, §4.2).

F = q + μp, Q = q + βp, μ = β(εs) + μ̄(ε̇s), isotropic elasticity (E, ν), backward Euler
(`return_map`).  The three models of the paper differ only in the two evolution laws:

    rate-dependent     β from the material's dilatancy law, μ̄ from Eq 2.10
    rate-independent   β from the dilatancy law, μ̄ ≡ μ̄l (classic plasticity)
    no-dilatancy       β ≡ 0, μ̄ from Eq 2.10 (the Bingham-like fluid model)

Each variant builds its two laws once, at construction; `Material.law` builds the variant its
`model` names, once per Material.  History per point: eps_s (accumulated plastic shear strain),
eps_v (plastic volumetric strain, > 0 dilation) and rate (plastic ε̇s [1/s] of the last step).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from .law import IsotropicElastic, Law
from .laws import ConstantFriction, NoDilatancy, ResidualFriction
from .return_map import APEX, return_map

if TYPE_CHECKING:
    from .params import Material
    import numpy as np

    from .law import LawState
    from .return_map import Update


class GranularLaw(IsotropicElastic, Law):
    """The cone of one `Material`; subclasses choose β(εs) and μ̄(ε̇s)."""

    model = ""
    history = {"eps_s": 1, "eps_v": 1, "rate": 1}

    def __init__(self, material: Material) -> None:
        self.material = material
        self.E, self.nu, self.rate_star = material.E, material.nu, material.rate_star
        self.beta_law = self._beta(material)
        self.mu_bar_law = self._mu_bar(material)

    def _beta(self, material):
        return material.dilatancy

    def _mu_bar(self, material):
        return ResidualFriction(material.mu_l, material.mu_u, material.rate_star)

    def evaluate(self, strain: np.ndarray, state: LawState, dt: float, guess: Update | None = None) -> Update:
        """`return_map` from `state`; `guess` (the previous response of the same points, e.g. the
        last Newton iterate) warm-starts the local Newton with its Δλ = Δεs and lends its
        tangent buffer (so do not keep using `guess.tangent` after this call)."""
        warm = None if guess is None else guess.eps_s - state.eps_s
        return return_map(self, state, strain, dt, guess=warm, out=guess)

    def fields(self, response: Update) -> dict[str, np.ndarray]:
        """eps_s, eps_v, rate [1/s], mu_bar, beta and regime (0 elastic, 1 cone, 2 apex) per point."""
        r = response
        return {"eps_s": r.eps_s, "eps_v": r.eps_v, "rate": r.rate, "mu_bar": r.mu_bar, "beta": r.beta,
                "regime": r.regime.astype(float)}

    def degenerate(self, response: Update) -> np.ndarray:
        """Apex points: the tangent of the cohesionless apex σ = 0 is zero."""
        return response.regime == APEX

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.material!r})"


class RateDependentLaw(GranularLaw):
    """The full model: β(εs) from the dilatancy law, μ̄(ε̇s) from Eq 2.10."""

    model = "rate-dependent"


class RateIndependentLaw(GranularLaw):
    """Classic plasticity: μ̄ ≡ μ̄l, no rate term."""

    model = "rate-independent"

    def _mu_bar(self, material):
        return ConstantFriction(material.mu_l)


class NoDilatancyLaw(GranularLaw):
    """β ≡ 0: μ = μ̄(ε̇s), isochoric flow (the Bingham-like fluid model)."""

    model = "no-dilatancy"

    def _beta(self, material):
        return NoDilatancy()


VARIANTS = {cls.model: cls for cls in (RateDependentLaw, RateIndependentLaw, NoDilatancyLaw)}

