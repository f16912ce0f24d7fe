"""An internal length for the cone: an implicit-gradient friction (micromorphic form).

The paper's local law has no length scale: once the cone loses ellipticity its band is one or
two elements wide on every mesh.  Here the friction gains a term that penalises a plastic
shear strain above its neighbourhood's average (Forest 2009's micromorphic approach in the
implicit-gradient form of Peerlings et al. 1996 and Engelen et al. 2003):

    μ = β(εs) + μ̄(ε̇s) + g (εs − ε̄),     ε̄ − ℓ²∇²ε̄ = εs in the body,  ∇ε̄·n = 0 on its boundary,

with ε̄ a nodal field that the finite-element problem solves for beside u
(`fem.nonlocal_field`), ℓ [m] the internal length and g [-] the gradient modulus.  Why:

- homogeneous states are the local law's (ε̄ = εs there), so the paper's calibration, the
  element tests and the curve up to the band stand;
- a perturbation of wavenumber k sees the hardening β' + g ℓ²k²/(1 + ℓ²k²): long waves soften
  as in the local law, waves shorter than ~ℓ are stiffened by up to g, so a band has a width
  of the order of ℓ.  The over-nonlocal alternative (β at κ = m ε̄ + (1 − m) εs, m > 1) sees
  β'(1 − m ℓ²k²/(1 + ℓ²k²)) instead, which turns the *hardening* branch of β (before its
  peak, where this cone localizes, being non-associative) into softening at every short
  wave: measured on the 80 × 140 mm sample at h = ℓ = 10 mm, its weak disc failed at
  εa = 1.4 %, where the local law runs to the end (2026-12-18);
- the gradient term acts on the friction only (yield), not on the dilatancy of the flow:
  Q = q + β(εs)p keeps the paper's plastic potential, and μ̄ keeps its local rate.

In 1D, with the stress uniform in the zone and a softening slope β' < 0 (g > −β'), the plastic
zone is 2ℓ/√(γ − 1) (π − arctan √(γ − 1)) wide, γ = g/(g + β') (`zone_width`).

The law is the cone of a `GranularLaw` with the same history; `evaluate` takes ε̄ at the
points as `nonlocal_value` and the response carries the coupling blocks
(`material.coupling`) that the block Jacobian needs.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import require
from . import granular
from .granular import return_map
from .law import Law

if TYPE_CHECKING:
    from .granular import GranularLaw
    from .params import Material
    from .law import LawState, Response


class GradientLaw(Law):
    """`base` (a `GranularLaw`, or a `Material`: its `.law`) with the gradient friction:
    μ = β(εs) + μ̄(ε̇s) + g(εs − ε̄).
    length ℓ [m] (> 0: the internal length of the ε̄ equation, which `fem` solves), g [-]
    (> 0: the gradient modulus, a friction per unit of plastic shear strain)."""

    nonlocal_variable = "eps_s"

    def __init__(self, base: GranularLaw | Material, length: float, g: float) -> None:
        base = getattr(base, "law", base)          # a Material: its model variant's law
        require("base", base, isinstance(base, granular.GranularLaw),
                "a GranularLaw (the cone: Material.law) or a Material")
        require("length", length, _finite(length) and length > 0, "a finite number > 0 (m)")
        require("g", g, _finite(g) and g > 0, "a finite number > 0 (gradient modulus)")
        self.base, self.length, self.g = base, float(length), float(g)
        self.ncomp, self.history, self.model = base.ncomp, base.history, base.model
        self.E, self.nu = base.E, base.nu

    def evaluate(self, strain: np.ndarray, state: LawState, dt: float,
                 guess: Response | None = None,
                 nonlocal_value: np.ndarray | None = None) -> Response:
        """The cone's return from `state` with the gradient friction; `nonlocal_value` is ε̄ at
        the points (None: ε̄ = εs,n, i.e. no gradient friction at the committed state)."""
        ebar = state.eps_s if nonlocal_value is None else np.asarray(nonlocal_value, dtype=float)
        warm = None if guess is None else guess.eps_s - state.eps_s
        return return_map(self.base, state, strain, dt, guess=warm, out=guess,
                          gradient=(ebar, self.g))

    def elastic_tangent(self, ncomp: int) -> np.ndarray:
        """The base cone's elastic Mandel matrix (ncomp, ncomp) [Pa]."""
        return self.base.elastic_tangent(ncomp)

    def fields(self, response: Response) -> dict[str, np.ndarray]:
        """The base cone's per-point output fields (eps_s, mu_bar, beta, rate [1/s], ...)."""
        return self.base.fields(response)

    def degenerate(self, response: Response) -> np.ndarray:
        """The base cone's degenerate points (at the apex): bool (N,)."""
        return self.base.degenerate(response)

    @property
    def K(self) -> float:
        """Bulk modulus [Pa] of the base law."""
        return self.base.K

    @property
    def G(self) -> float:
        """Shear modulus [Pa] of the base law."""
        return self.base.G

    def __repr__(self) -> str:
        return f"GradientLaw({self.base!r}, length={self.length!r}, g={self.g!r})"


def zone_width(length: float, g: float, softening: float) -> float:
    """Width [m] of the plastic zone of the gradient law in 1D when the stress in the zone is
    uniform and the friction alone sets it, with the friction's slope `softening` = dβ/dεs < 0
    at the state and the gradient modulus g > −softening.

    In the zone β(εs) + g(εs − ε̄) is uniform; linearised, dεs = α + γ dε̄ with
    γ = g/(g + β') > 1, and ε̄ − ℓ²ε̄'' = εs becomes ℓ²ε̄'' = (1 − γ)ε̄ − α: ε̄ = C + A cos kx,
    k = √(γ − 1)/ℓ.  Outside, εs keeps its value and ε̄ decays as exp(−|x|/ℓ).  Continuity of
    ε̄, ε̄' and of εs (no jump at the elastic-plastic edge) at x = ±a gives
    tan ka = −√(γ − 1), ka in (π/2, π), so the width 2a is `width_from_slope(ℓ, γ)`."""
    require("softening", softening, softening < 0, "< 0 (no zone while the friction hardens)")
    require("g", g, g + softening > 0, f"> {-softening:g} (-softening: short waves stay stable)")
    return width_from_slope(length, g / (g + softening))


def width_from_slope(length: float, g: float) -> float:
    """Plastic-zone width [m] of ε̄ − ℓ²ε̄'' = εs when, in the zone at fixed stress rate,
    dεs = α + g dε̄ with g > 1 (the linearised incremental problem; see `localized_width`)."""
    require("g", g, g > 1, "> 1 (no localized zone otherwise)")
    r = math.sqrt(g - 1.0)
    return 2.0 * length / r * (math.pi - math.atan(r))


def _finite(x) -> bool:
    return isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(x)
