"""The paper's granular cone as a `Law`, one class per model variant (§2, §4.2).

F = q + μp, Q = q + βp, μ = β(εs) + μ̄(ε̇s), isotropic elasticity (E, ν), backward Euler
(`return_map` below, on the blocked kernel of `material.return_map`).  The three models of
the paper (`MODELS`) differ only in the two evolution laws (`material.evolution`):

    rate-dependent     β from the material's dilatancy law, μ̄ from Eq 2.10
    rate-independent   β from the dilatancy law, μ̄ ≡ μ̄l (classic plasticity)
    no-dilatancy       β ≡ 0, μ̄ from Eq 2.10 (the Bingham-like fluid model)

Each variant builds its two laws once, at construction; `params.Material.law` builds the
variant its `model` names, once per Material.  History per point: eps_s (accumulated plastic
shear strain), eps_v (plastic volumetric strain, > 0 dilation) and rate (plastic ε̇s [1/s] of
the last step).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError, require
from .evolution import ConstantFriction, NoDilatancy, ResidualFriction
from .law import IsotropicElastic, Law
from .return_map import APEX, ConeStep, cone_return

if TYPE_CHECKING:
    import numpy.typing as npt

    from .law import LawState, Response


class GranularLaw(IsotropicElastic, Law):
    """The cone with elasticity E [Pa], nu [-], the residual friction mu_l, mu_u [-],
    rate_star [1/s] of Eq 2.10 and the dilatancy law β(εs) `dilatancy`; subclasses choose
    β(εs) and μ̄(ε̇s) from them."""

    model = ""
    history = {"eps_s": 1, "eps_v": 1, "rate": 1}

    def __init__(self, E: float, nu: float, mu_l: float, mu_u: float, rate_star: float,
                 dilatancy: object) -> None:
        self.parameters = {"E": E, "nu": nu, "mu_l": mu_l, "mu_u": mu_u, "rate_star": rate_star,
                           "dilatancy": dilatancy}
        self.E, self.nu, self.rate_star = E, nu, rate_star
        self.beta_law = self._beta(dilatancy)
        self.mu_bar_law = self._mu_bar(mu_l, mu_u, rate_star)

    @staticmethod
    def of_model(model: str) -> type[GranularLaw]:
        """The class of the model variant `model` (one of `MODELS`)."""
        return _LAWS[MODELS.index(model)]

    def _beta(self, dilatancy):
        return dilatancy

    def _mu_bar(self, mu_l, mu_u, rate_star):
        return ResidualFriction(mu_l, mu_u, rate_star)

    def evaluate(self, strain: np.ndarray, state: LawState, dt: float,
                 guess: Response | None = None) -> Response:
        """`return_map` from `state`; `guess` (the previous response of the same points, e.g.
        the last Newton iterate) warm-starts the local Newton with its Δλ = Δεs and lends its
        tangent buffer (so do not keep using `guess.tangent` after this call)."""
        warm = None if guess is None else guess.eps_s - state.eps_s
        return return_map(self, state, strain, dt, guess=warm, out=guess)

    def fields(self, response: Response) -> dict[str, np.ndarray]:
        """eps_s, eps_v, rate [1/s], mu_bar, beta and regime (0 elastic, 1 cone, 2 apex) per
        point."""
        r = response
        return {"eps_s": r.eps_s, "eps_v": r.eps_v, "rate": r.rate, "mu_bar": r.mu_bar,
                "beta": r.beta, "regime": r.regime.astype(float)}

    def degenerate(self, response: Response) -> np.ndarray:
        """Apex points: the tangent of the cohesionless apex σ = 0 is zero."""
        return response.regime == APEX

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters.items())
        return f"{type(self).__name__}({args})"


class RateDependentLaw(GranularLaw):
    """The full model: β(εs) from the dilatancy law, μ̄(ε̇s) from Eq 2.10."""

    model = "rate-dependent"


class RateIndependentLaw(GranularLaw):
    """Classic plasticity: μ̄ ≡ μ̄l, no rate term."""

    model = "rate-independent"

    def _mu_bar(self, mu_l, mu_u, rate_star):
        return ConstantFriction(mu_l)


class NoDilatancyLaw(GranularLaw):
    """β ≡ 0: μ = μ̄(ε̇s), isochoric flow (the Bingham-like fluid model)."""

    model = "no-dilatancy"

    def _beta(self, dilatancy):
        return NoDilatancy()


_LAWS = (RateDependentLaw, RateIndependentLaw, NoDilatancyLaw)
MODELS = tuple(cls.model for cls in _LAWS)   # the paper's model variants, by name


def return_map(law: GranularLaw, state: LawState, strain: npt.ArrayLike, dt: float, *,
               tangent: bool = True, guess: np.ndarray | None = None,
               out: Response | None = None, tol: float = 1e-12, maxiter: int = 30,
               gradient: tuple[np.ndarray, float] | None = None) -> Response:
    """Return-map all points of `state` (a `LawState` with history eps_s, eps_v, rate) to total
    strain `strain` (N, ncomp) over time step `dt` [s] with the cone of `law`.

    `guess` (N,) optional starting Δλ per point (only its cone points are used).
    `out`: an earlier `Response` of the same shape whose tangent array is overwritten (saves
    allocating and first-touching N·ncomp² floats at every Newton iteration).
    The tangent is built lazily, on the first access of `Response.tangent`.
    `gradient` = (ε̄ (N,), g): μ gains the gradient friction g(εs − ε̄) (`material.gradient`);
    the `Response` then also carries its coupling blocks (lazily, `Response.coupling`).
    Returns a `Response` (history eps_s, eps_v, rate; mu_bar, beta, regime per point;
    iterations, residuals, failed); `tangent` (N, ncomp, ncomp) is dσ/dε, non-symmetric on
    the cone."""
    require("law", type(law).__name__, isinstance(law, GranularLaw),
            "a material.granular.GranularLaw (a Material's is its .law)")
    strain = np.asarray(strain, dtype=float)
    require("dt", dt, np.isfinite(dt) and dt > 0, "> 0 (s)")
    if not np.isfinite(strain).all():   # the per-point test (a slow row reduction) only then
        bad = ~np.isfinite(strain).all(axis=1)
        raise ParameterError(f"strain is not finite at {int(bad.sum())} point(s), first index "
                             f"{int(np.argmax(bad))}; expected finite numbers")
    ebar, g = (None, 0.0) if gradient is None else gradient
    scale = 1.0 / (dt * law.rate_star) if law.model != "rate-independent" else 0.0
    step = ConeStep(law.K, law.G, law.beta_law, law.mu_bar_law, dt, scale, g)
    return cone_return(step, state, strain, tangent=tangent, guess=guess, out=out, tol=tol,
                       maxiter=maxiter, ebar=ebar)
