"""The law interface at the Gauss points: what `fem.PlasticityProblem` needs from a material.

A law maps, for N points at once, total strains (Mandel rows, tension positive) and the
committed state to stresses, a consistent tangent and a trial state, over a time step dt [s]:

    response = law.evaluate(strain, state, dt, guess=None)   # nothing committed
    state.commit(response)                                   # after a converged global step

Rows have `law.ncomp` components: 4 = the plane-strain subspace [xx, yy, zz, √2 xy] (the
finite-element problem uses these, with εzz = 0), 6 = 3D [xx, yy, zz, √2 yz, √2 xz, √2 xy].
`law.history` declares the per-point state beyond stress and strain (name → width), so the
caller can store, checkpoint and merge it without knowing the law.  The granular cone
(`material.granular`) and von Mises (`material.mises`) are two implementations.

A response carries `stress` (N, ncomp), `strain` (N, ncomp), the history arrays by name as
attributes, `tangent` (N, ncomp, ncomp) dσ/dε (it may be built lazily, on first access),
`failed` (points whose local solve did not converge), `degenerate` (a bool mask of points whose
tangent is singular, e.g. the apex of a cohesionless cone, or None) and `fields()` (per-point
output arrays by name).  `Response` below is that container (the cone's return map
returns one, with mu_bar, beta, regime and its local iterations); `LawState` the state.

A nonlocal law (one with an internal length) also has `nonlocal_variable` (the history array
it averages, e.g. "eps_s") and `length` [m]; its `evaluate` takes `nonlocal_value` (N,), the
averaged field at the points, and its response carries `coupling`: source (N,) (the local
variable), d_source_d_strain (N, ncomp), d_stress_d_nonlocal (N, ncomp) [Pa] and
d_source_d_nonlocal (N,).  `fem.PlasticityProblem` then solves for the averaged field beside
the displacement (`fem.nonlocal_field`); `material.gradient.GradientLaw` is one such law.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from .tensors import elastic_matrix

if TYPE_CHECKING:
    from collections.abc import Callable

    import numpy.typing as npt

    Tangent = np.ndarray | Callable[[], np.ndarray] | None    # an array, or what builds it
    Coupling = dict | Callable[[], dict] | None


class LawState:
    """Per-point state at the last accepted step: `stress`, `strain` (N, ncomp) rows and the
    law's history arrays, reachable by name (``state.eps_s``)."""

    def __init__(self, stress: np.ndarray, strain: np.ndarray, **history: np.ndarray) -> None:
        self.stress, self.strain, self.history = stress, strain, history

    def __getattr__(self, name: str) -> np.ndarray:
        history = self.__dict__.get("history", {})
        if name in history:
            return history[name]
        raise AttributeError(name)

    @classmethod
    def initial(cls, n: int, ncomp: int, history: Mapping[str, int],
                stress: npt.ArrayLike | None = None) -> "LawState":
        """Zero strain and history, `stress` (a row or (n, ncomp) rows [Pa]) or zero."""
        s = np.zeros((n, ncomp))
        if stress is not None:
            s[:] = stress
        hist = {k: np.zeros(n) if w == 1 else np.zeros((n, w)) for k, w in history.items()}
        return cls(s, np.zeros((n, ncomp)), **hist)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every per-point array by name: stress, strain and the history."""
        return {"stress": self.stress, "strain": self.strain, **self.history}

    def take(self, idx: np.ndarray | slice) -> "LawState":
        """The state of the points `idx` (a copy)."""
        return type(self)(**{k: v[idx] for k, v in self.arrays().items()})

    def copy(self) -> "LawState":
        """A deep copy (every per-point array copied)."""
        return type(self)(**{k: v.copy() for k, v in self.arrays().items()})

    def assign(self, arrays: Mapping[str, npt.ArrayLike]) -> None:
        """Overwrite every array in place from `arrays` (same names and shapes)."""
        for k, v in self.arrays().items():
            v[...] = arrays[k]

    def commit(self, response: Response) -> None:
        """Take the trial values of a converged step: stress, strain and each history array."""
        self.stress[...] = response.stress
        self.strain[...] = response.strain
        for k, v in self.history.items():
            v[...] = getattr(response, k)


class Response:
    """A law's trial values for one step (see the module docstring): history arrays and extra
    per-point arrays by name as attributes (``response.eps_s``, ``response.regime``).

    `tangent` and `coupling` may be given as callables that build them: they are built on first
    access (a Newton loop's last residual evaluation, which needs no Jacobian, never pays for
    them).  `iterations` (N,) and `residuals` (max relative residual per iteration) report a
    law's local solve, if it has one (else None and [])."""

    def __init__(self, stress: np.ndarray, strain: np.ndarray, tangent: Tangent, history: dict,
                 failed: int = 0, degenerate: np.ndarray | None = None, extra: dict | None = None,
                 coupling: Coupling = None, iterations: np.ndarray | None = None,
                 residuals: list | None = None) -> None:
        self.stress, self.strain, self.history = stress, strain, history
        self.tangent, self.coupling = tangent, coupling
        self.failed, self.degenerate = failed, degenerate
        self.extra = {} if extra is None else extra
        self.iterations = iterations
        self.residuals = [] if residuals is None else residuals

    def __getattr__(self, name: str) -> np.ndarray:
        for arrays in (self.__dict__.get("history", {}), self.__dict__.get("extra", {})):
            if name in arrays:
                return arrays[name]
        raise AttributeError(name)

    @property
    def ok(self) -> bool:
        """True when every point's local solve converged."""
        return self.failed == 0

    @property
    def tangent(self) -> np.ndarray | None:
        """dσ/dε (N, ncomp, ncomp), built on first access if it was given as a callable."""
        if callable(self._tangent):
            self._tangent = self._tangent()
        return self._tangent

    @tangent.setter
    def tangent(self, value: Tangent) -> None:
        self._tangent = value

    def tangent_built(self) -> np.ndarray | None:
        """The tangent array if it was built (None while it is still a callable)."""
        return None if callable(self._tangent) else self._tangent

    @property
    def coupling(self) -> dict | None:
        """A nonlocal law's blocks (`fem.nonlocal_field`), built on first access; else None."""
        if callable(self._coupling):
            self._coupling = self._coupling()
        return self._coupling

    @coupling.setter
    def coupling(self, value: Coupling) -> None:
        self._coupling = value

    def fields(self) -> dict[str, np.ndarray]:
        """Per-point output fields: the history (scalar entries) and any extra arrays."""
        return {**{k: v for k, v in self.history.items() if v.ndim == 1}, **self.extra}


class Law(ABC):
    """A small-strain law on Mandel rows, evaluated for many points in one call."""

    ncomp: int = 4
    history: dict = {}

    @abstractmethod
    def evaluate(self, strain: np.ndarray, state: LawState, dt: float,
                 guess: Response | None = None) -> Response:
        """Response of all points from the committed `state` to total `strain` (N, ncomp) over
        `dt` [s].  `guess`: this law's previous response for the same points (a warm start)."""

    @abstractmethod
    def elastic_tangent(self, ncomp: int) -> np.ndarray:
        """The elastic stiffness C (ncomp, ncomp) [Pa]: kept in the Jacobian at degenerate
        points."""

    def initial_state(self, n: int, ncomp: int, stress: npt.ArrayLike | None = None) -> LawState:
        """The state before the first step (zero strain and history, `stress` [Pa])."""
        return LawState.initial(n, ncomp, self.history, stress)

    def fields(self, response: Response) -> dict[str, np.ndarray]:
        """Per-point output arrays (N,) by name (for cell averages, XDMF)."""
        return response.fields()

    def material_tangent(self, response: Response) -> np.ndarray:
        """dσ/dε of the material (N, ncomp, ncomp) for analysis (loss of ellipticity): the
        response's tangent, unless the law hands the Jacobian another one (`implex.Implex`)."""
        return response.tangent

    def follow_loading(self, ratio: float | None, dt: float, last_dt: float) -> None:
        """Told before each step's evaluations: `ratio` = this step's boundary-data increment
        over the last one (None: not proportional or unknown; 0: unchanged), dt and the last
        step's dt.  Laws that extrapolate their state in time (`implex.Implex`) use it;
        others ignore it."""

    def degenerate(self, response: Response) -> np.ndarray | None:
        """Mask of points whose tangent is singular (or None): the Jacobian keeps a small
        fraction of `elastic_tangent` there; the residual stays exact."""
        return response.degenerate


class IsotropicElastic:
    """Mix-in: `E` [Pa] and `nu` give K, G [Pa] and C."""

    @property
    def K(self) -> float:
        """Bulk modulus [Pa]."""
        return self.E / (3.0 * (1.0 - 2.0 * self.nu))

    @property
    def G(self) -> float:
        """Shear modulus [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    def elastic_tangent(self, ncomp: int) -> np.ndarray:
        """The isotropic elastic Mandel matrix (ncomp, ncomp) from K and G [Pa]."""
        return elastic_matrix(self.K, self.G, ncomp)
