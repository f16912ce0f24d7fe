"""The evolution laws of the paper's cone: dilatancy β(εs) (`PeakDilatancy`, Eq 2.9, or a
measured table) and residual friction μ̄(ε̇s) (`ResidualFriction`, Eq 2.10).

Every law returns its value and its derivative, vectorised over numpy arrays, because the
return map needs both for the consistent tangent.  εs is the accumulated plastic shear strain
(dimensionless) and ε̇s the plastic shear strain rate in 1/s (or 1/pseudo-time, see the scene).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import numpy as np

from ..errors import ParameterError, require, require_finite

if TYPE_CHECKING:
    import numpy.typing as npt


@dataclass(frozen=True)
class PeakDilatancy:
    """β(εs) = β* (εs/εs*) exp(1 − εs/εs*), Eq 2.9 of the paper: a single peak β* at εs = εs*,
    zero at 0 and ∞."""

    beta_star: float
    eps_star: float

    def __post_init__(self) -> None:
        require_finite("beta_star", self.beta_star)
        require("beta_star", self.beta_star, self.beta_star >= 0, ">= 0")
        require_finite("eps_star", self.eps_star)
        require("eps_star", self.eps_star, self.eps_star > 0, "> 0")

    def __call__(self, eps_s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(eps_s, dtype=float) / self.eps_star
        rest = 1.0 - x
        e = np.exp(rest)
        return self.beta_star * x * e, (self.beta_star / self.eps_star) * rest * e

    @property
    def beta_max(self) -> float:
        """The largest β of Eq 2.9, β* at εs = εs* [-]."""
        return self.beta_star


def psi_to_beta(psi_rad: npt.ArrayLike, mapping: str = "tan") -> np.ndarray:
    """Dilation angle ψ → dilatancy β.

    ``"tan"`` is the paper's Eq 4.3, β = tan ψ.  ``"plane-strain"`` is the exact plane-strain
    relation for Q = q + βp, β = 3 sin ψ / √(3 + sin²ψ) (docs/model.md, "Stress ratios")."""
    psi = np.asarray(psi_rad, dtype=float)
    if mapping == "tan":
        return np.tan(psi)
    if mapping == "plane-strain":
        s = np.sin(psi)
        return 3.0 * s / np.sqrt(3.0 + s * s)
    raise ParameterError(f"psi_mapping = {mapping!r} is not allowed; expected 'tan' or "
                         "'plane-strain'")


@dataclass(frozen=True)
class TableDilatancy:
    """β(εs) linearly interpolated from a measured dilation-angle table ψ(εs) (§4.2).

    Held constant beyond the last row.  `eps_s` must start at >= 0 and increase strictly."""

    eps_s: tuple
    beta: tuple
    source: str = "table"

    def __post_init__(self) -> None:
        e = np.asarray(self.eps_s, dtype=float)
        b = np.asarray(self.beta, dtype=float)
        require("dilatancy table", f"{len(e)} rows", len(e) >= 2 and len(e) == len(b),
                "at least two rows of (eps_s, psi_deg)")
        require("dilatancy table eps_s", e.tolist(), bool(np.all(np.isfinite(e))), "finite numbers")
        require("dilatancy table beta", b.tolist(), bool(np.all(np.isfinite(b))), "finite numbers")
        require("dilatancy table eps_s", e.tolist(), bool(e[0] >= 0 and np.all(np.diff(e) > 0)),
                "values >= 0, strictly increasing")
        require("dilatancy table beta", b.tolist(), bool(np.all(b >= 0)),
                ">= 0 (psi in [0, 90) degrees)")

    @classmethod
    def from_psi(cls, eps_s: Iterable[float], psi_deg: npt.ArrayLike, mapping: str = "tan",
                 source: str = "table") -> TableDilatancy:
        """A table from dilation angles ψ [°] at plastic shear strains εs [-], mapped to β by
        `psi_to_beta` ("tan": β = tan ψ, Eq 4.3)."""
        psi = np.asarray(psi_deg, dtype=float)
        require("dilatancy table psi_deg", psi.tolist(), bool(np.all((psi >= 0) & (psi < 90))),
                "in [0, 90)")
        beta = psi_to_beta(np.radians(psi), mapping)
        return cls(tuple(float(v) for v in eps_s), tuple(float(v) for v in beta), source)

    @classmethod
    def from_csv(cls, path: str | Path, mapping: str = "tan") -> TableDilatancy:
        """Read columns ``eps_s, psi_deg`` (lines starting with # are comments)."""
        path = Path(path)
        try:
            with path.open() as f:
                lines = (line for line in f if not line.lstrip().startswith("#"))
                rows = [r for r in csv.reader(lines) if r]
        except OSError as exc:
            raise ParameterError(f"dilatancy table {str(path)!r} cannot be read: {exc}") from None
        header = [c.strip() for c in rows[0]] if rows else []
        require(f"dilatancy table {path.name} header", header, header[:2] == ["eps_s", "psi_deg"],
                "first columns 'eps_s, psi_deg'")
        try:
            data = [(float(r[0]), float(r[1])) for r in rows[1:]]
        except (ValueError, IndexError):
            raise ParameterError(f"dilatancy table {path.name} has a malformed row; expected "
                                 "two numbers per row") from None
        e, psi = zip(*data) if data else ((), ())
        return cls.from_psi(e, psi, mapping, source=str(path))

    def __call__(self, eps_s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(eps_s, dtype=float)
        e = np.asarray(self.eps_s)
        b = np.asarray(self.beta)
        slope = np.diff(b) / np.diff(e)
        k = np.clip(np.searchsorted(e, x, side="right") - 1, 0, len(e) - 2)
        inside = (x >= e[0]) & (x < e[-1])
        value = np.where(x >= e[-1], b[-1], np.where(x < e[0], b[0], b[k] + slope[k] * (x - e[k])))
        return value, np.where(inside, slope[k], 0.0)

    @property
    def beta_max(self) -> float:
        """The largest β of the table [-]."""
        return max(self.beta)


@dataclass(frozen=True)
class NoDilatancy:
    """β ≡ 0: the Bingham-like fluid model."""

    def __call__(self, eps_s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        z = np.zeros_like(np.asarray(eps_s, dtype=float))
        return z, z

    beta_max = 0.0


@dataclass(frozen=True)
class ResidualFriction:
    """μ̄(ε̇s) = μ̄l + (μ̄u − μ̄l) ε̇s/(ε̇s + ε̇s*)  (Eq 2.10, written finite at ε̇s = 0).

    `mu_l`, `mu_u` dimensionless, `rate_star` in 1/s; μ̄ = (μ̄l + μ̄u)/2 at ε̇s = ε̇s*."""

    mu_l: float
    mu_u: float
    rate_star: float

    def __post_init__(self) -> None:
        require_finite("mu_l", self.mu_l)
        require("mu_l", self.mu_l, self.mu_l > 0, "> 0")
        require_finite("mu_u", self.mu_u)
        require("mu_u", self.mu_u, self.mu_u >= self.mu_l, f">= mu_l = {self.mu_l}")
        require_finite("rate_star", self.rate_star)
        require("rate_star", self.rate_star, self.rate_star > 0, "> 0 (1/s)")

    def __call__(self, rate: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        r = np.maximum(np.asarray(rate, dtype=float), 0.0)
        d = r + self.rate_star
        jump = self.mu_u - self.mu_l
        return self.mu_l + jump * r / d, jump * self.rate_star / (d * d)

    def inverse(self, mu_bar: npt.ArrayLike) -> np.ndarray:
        """ε̇s at which μ̄(ε̇s) = `mu_bar` (for μ̄l <= mu_bar < μ̄u)."""
        m = np.asarray(mu_bar, dtype=float)
        return self.rate_star * (m - self.mu_l) / (self.mu_u - m)


@dataclass(frozen=True)
class ConstantFriction:
    """μ̄ ≡ μ̄l: classic rate-independent plasticity."""

    mu_l: float

    def __call__(self, rate: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        r = np.asarray(rate, dtype=float)
        return np.full_like(r, self.mu_l), np.zeros_like(r)

    def inverse(self, mu_bar: npt.ArrayLike) -> NoReturn:
        """Refused: a rate-independent μ̄ has no rate that gives it (raises ParameterError)."""
        raise ParameterError("the rate-independent model has no rate for a given mu_bar")


def plane_strain_sin_phi(mu: npt.ArrayLike, beta: npt.ArrayLike) -> np.ndarray:
    """sin φ_ps of the plane-strain limit state of F = q + μp, Q = q + βp (q = √(3 J2)).

    A limit state exists only while this stays below 1 (docs/model.md, "Stress ratios")."""
    mu = np.asarray(mu, dtype=float)
    beta = np.asarray(beta, dtype=float)
    return (mu / math.sqrt(3.0)) * np.sqrt(1.0 - beta**2 / 9.0) / (1.0 - mu * beta / 9.0)
