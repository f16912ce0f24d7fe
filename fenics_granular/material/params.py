"""Validated material parameters (`Material`) and the paper's calibration.

Units: E in Pa, rates in 1/s (or 1/pseudo-time — the scene says which), angles in degrees
where the name says `_deg`; everything else dimensionless.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ParameterError, require, require_finite, warn
from .evolution import (NoDilatancy, PeakDilatancy, ResidualFriction, TableDilatancy,
                        plane_strain_sin_phi)
from .granular import MODELS, GranularLaw
from .law import IsotropicElastic

if TYPE_CHECKING:
    from collections.abc import Mapping

    from .evolution import ConstantFriction


@dataclass(frozen=True)
class Material(IsotropicElastic):
    """Elastic–plastic cone F = q + μp, Q = q + βp with μ = β(εs) + μ̄(ε̇s).

    E [Pa], nu [-]: isotropic elasticity.  mu_l, mu_u [-], rate_star [1/s]: Eq 2.10.
    dilatancy: `PeakDilatancy` or `TableDilatancy`.  model: one of `MODELS` —
    ``rate-dependent`` (full), ``rate-independent`` (μ̄ = μ̄l), ``no-dilatancy`` (β = 0).
    """

    E: float
    nu: float
    mu_l: float
    mu_u: float
    rate_star: float
    dilatancy: object = field(default_factory=lambda: PeakDilatancy(0.2, 0.05))
    model: str = "rate-dependent"

    def __post_init__(self) -> None:
        require_finite("E", self.E)
        require("E", self.E, self.E > 0, "> 0 (Pa)")
        require_finite("nu", self.nu)
        require("nu", self.nu, -1.0 < self.nu < 0.5, "in (-1, 0.5)")
        require("model", self.model, self.model in MODELS, f"one of {MODELS}")
        ResidualFriction(self.mu_l, self.mu_u, self.rate_star)  # validates the three
        require("dilatancy", type(self.dilatancy).__name__,
                isinstance(self.dilatancy, (PeakDilatancy, TableDilatancy, NoDilatancy)),
                "PeakDilatancy, TableDilatancy or NoDilatancy")

    @cached_property
    def law(self) -> GranularLaw:
        """The `material.granular` law of this model variant, built once (a `Law` for
        `fem.PlasticityProblem` and `driver`, and what `granular.return_map` takes)."""
        return GranularLaw.of_model(self.model)(self.E, self.nu, self.mu_l, self.mu_u,
                                                self.rate_star, self.dilatancy)

    @property
    def beta_law(self) -> PeakDilatancy | TableDilatancy | NoDilatancy:
        """β(εs) of this model (built once, with `law`)."""
        return self.law.beta_law

    @property
    def mu_bar_law(self) -> ResidualFriction | ConstantFriction:
        """μ̄(ε̇s) of this model (built once, with `law`)."""
        return self.law.mu_bar_law

    def with_model(self, model: str) -> Material:
        """The same parameters with another `model` (one of MODELS)."""
        return replace(self, model=model)

    def check_plane_strain(self, refuse: bool = False) -> float:
        """Warn (or raise) when μ = β + μ̄ can reach sin φ_ps >= 1 in plane strain."""
        beta = self.beta_law.beta_max
        mu_bar = self.mu_l if self.model == "rate-independent" else self.mu_u
        s = float(plane_strain_sin_phi(beta + mu_bar, beta))
        if s >= 1.0 or (beta + mu_bar) * beta >= 9.0:
            name = "mu_l" if self.model == "rate-independent" else "mu_u"
            msg = (f"plane strain: {name} = {mu_bar:g} with max beta = {beta:g} gives "
                   f"sin(phi_ps) = {s:.3f} >= 1: no plane-strain limit state exists at that "
                   f"friction "
                   f"(needs mu < sqrt(3) at beta = 0, less with dilatancy)")
            if refuse:
                raise ParameterError(msg)
            warn(msg)
        return s

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base_dir: str | Path = ".") -> Material:
        """Build from a scene-file table (keys as the field names; dilatancy as a sub-table
        ``{law = "eq29", beta_star, eps_star}`` or ``{law = "table", file, psi_mapping}``)."""
        d = dict(d)
        known = {"E", "nu", "mu_l", "mu_u", "rate_star", "dilatancy", "model"}
        unknown = set(d) - known
        require("material keys", sorted(unknown), not unknown, f"a subset of {sorted(known)}")
        dil = dict(d.pop("dilatancy", {"law": "eq29", "beta_star": 0.2, "eps_star": 0.05}))
        law = dil.pop("law", "eq29")
        if law == "eq29":
            d["dilatancy"] = PeakDilatancy(**dil)
        elif law == "table":
            path = Path(dil.pop("file"))
            if not path.is_absolute():
                path = Path(base_dir) / path
            d["dilatancy"] = TableDilatancy.from_csv(path, dil.pop("psi_mapping", "tan"))
        elif law == "tan-psi":
            d["dilatancy"] = PeakDilatancy(math.tan(math.radians(dil.pop("psi_star_deg"))),
                                           dil.pop("eps_star"))
        else:
            raise ParameterError(f"dilatancy.law = {law!r} is not allowed; expected 'eq29', "
                                 "'tan-psi' or 'table'")
        return cls(**d)


def triaxial_calibration(model: str = "rate-dependent", E: float = 20e6,
                         nu: float = 0.25) -> Material:
    """The paper's §3 calibration: μ̄l = 0.9, μ̄u = 1.6, ε̇s* = 0.0085 /s, β* = 0.2, εs* = 0.05.

    E and ν are not given in the paper (rigid-plastic in §2); 20 MPa and 0.25 make the elastic
    strain at 25 kPa confinement negligible next to the plastic one."""
    return Material(E=E, nu=nu, mu_l=0.9, mu_u=1.6, rate_star=0.0085,
                    dilatancy=PeakDilatancy(0.2, 0.05), model=model)
