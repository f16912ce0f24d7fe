"""Laws bound to cells: the material of the owned Gauss points, evaluated per zone, and the
stress/tangent written into the quadrature functions that the forms read.

Each zone is one `material.law.Law` on the points of some cells, with its own committed state
(`law.initial_state`), so a weak disc can be another law object, or another law altogether.
Rows are the 4-component plane-strain Mandel rows [xx, yy, zz, √2 xy]; the forms see the
in-plane part (`IN_PLANE`).  The merged view over all points (`ZoneResponses.merged`) is built only
when asked for (commit-time measures, output), not at every Newton iteration.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError
from ..material.coupling import long_wave_tangent

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping, Sequence

    import numpy.typing as npt

    import dolfinx.fem

    from ..material.law import Law, Response
    from ..material.params import Material
    from .quadrature import QuadratureRule

IN_PLANE = [0, 1, 3]          # Mandel indices xx, yy, √2xy of the 4-component rows
NCOMP = 4


def as_law(obj: Law | Material, what: str = "law") -> Law:
    """A `Law` from a law or a `Material` (whose `.law` is its model variant)."""
    law = getattr(obj, "law", obj)
    if not callable(getattr(law, "evaluate", None)) or not hasattr(law, "elastic_tangent"):
        raise ParameterError(f"{what} = {obj!r} is not allowed; expected a material.law.Law "
                             "(evaluate, elastic_tangent, history) or a Material")
    return law


class Zone:
    """One law on a set of owned points (`idx` None: all of them) with its committed state."""

    def __init__(self, law: Law, idx: np.ndarray | None, n: int,
                 stress0: np.ndarray | None) -> None:
        self.law, self.idx = law, idx
        rows = stress0 if idx is None or stress0 is None or np.ndim(stress0) == 1 else stress0[idx]
        self.state = law.initial_state(n if idx is None else len(idx), NCOMP, rows)
        self.C = law.elastic_tangent(NCOMP)[np.ix_(IN_PLANE, IN_PLANE)]

    def select(self, rows: np.ndarray) -> np.ndarray:
        """The rows of this zone's points from an array over all points (all of them for the
        whole mesh)."""
        return rows if self.idx is None else rows[self.idx]


class LawPoints:
    """The zones of the owned Gauss points of `rule`: `law` everywhere except the cells of
    each (cells, law) in `zones` (later zones win).  `stress0`: initial stress row(s) [Pa]."""

    def __init__(self, rule: QuadratureRule, law: Law | Material,
                 zones: Iterable[tuple[npt.ArrayLike, Law | Material]] = (),
                 stress0: np.ndarray | None = None) -> None:
        self.rule = rule
        owner = np.zeros(rule.n_cells, dtype=np.int32)
        laws = [as_law(law)]
        for k, (cells, zone_law) in enumerate(zones, start=1):
            cells = np.asarray(cells, dtype=np.int64)
            owner[cells[cells < rule.n_cells]] = k
            laws.append(as_law(zone_law, f"zones[{k - 1}] law"))
        pts = np.repeat(owner, rule.n_points)
        used = [k for k in range(len(laws)) if (pts == k).any()]
        if len(used) <= 1:      # one law on this rank: no gather/scatter at all
            self.zones = [Zone(laws[used[0] if used else 0], None, rule.size, stress0)]
        else:
            self.zones = [Zone(laws[k], np.flatnonzero(pts == k), rule.size, stress0) for k in used]

    def evaluate(self, strain: np.ndarray, dt: float, guess: ZoneResponses | None = None,
                 nonlocal_value: np.ndarray | None = None) -> ZoneResponses:
        """Every zone's law from its committed state to `strain` (N, 4) → `ZoneResponses`.  `guess`:
        the previous ZoneResponses (warm start of the local solves); `nonlocal_value` (N,): the
        nonlocal field at the points, passed to every zone's (nonlocal) law."""
        parts = []
        for k, z in enumerate(self.zones):
            prev = None if guess is None else guess.parts[k]
            extra = {} if nonlocal_value is None else {"nonlocal_value": z.select(nonlocal_value)}
            parts.append(z.law.evaluate(z.select(strain), z.state, dt, prev, **extra))
        return ZoneResponses(self, parts)

    @property
    def laws(self) -> list[Law]:
        """The laws of this rank's zones."""
        return [z.law for z in self.zones]

    def commit(self, trial: ZoneResponses) -> None:
        """Commit each zone's part of the trial into that zone's state."""
        for z, part in zip(self.zones, trial.parts):
            z.state.commit(part)

    def follow_loading(self, ratio: float | None, dt: float, last_dt: float) -> None:
        """Tell every zone's law the step's loading ratio (`Law.follow_loading`)."""
        for z in self.zones:
            # optional for a law not derived from Law
            follow = getattr(z.law, "follow_loading", None)
            if follow is not None:
                follow(ratio, dt, last_dt)

    # -- committed state as flat arrays over all points (checkpoints) -----------------------
    def state_arrays(self) -> dict[str, np.ndarray]:
        """{name: (N, ...) array} of every zone's committed state, merged by name."""
        return merge([z.state.arrays() for z in self.zones], [z.idx for z in self.zones],
                     self.rule.size)

    def assign_state(self, arrays: Mapping[str, npt.ArrayLike]) -> None:
        """Overwrite every zone's committed state from merged `arrays` (as `state_arrays`)."""
        for z in self.zones:
            z.state.assign({k: z.select(np.asarray(v)) for k, v in arrays.items()})

    # -- into the quadrature functions ------------------------------------------------------
    def write_stress(self, trial: ZoneResponses, sigma: dolfinx.fem.Function) -> None:
        """In-plane stress into the owned entries of `sigma`, ghosts updated."""
        n = self.rule.size
        sig = sigma.x.array[: 3 * n].reshape(n, 3)
        for z, part in zip(self.zones, trial.parts):
            sel = slice(None) if z.idx is None else z.idx
            for i, a in enumerate(IN_PLANE):     # column copies: no (N, 3) temporaries
                sig[sel, i] = part.stress[:, a]
        sigma.x.scatter_forward()

    def write_tangent(self, trial: ZoneResponses, tangent: dolfinx.fem.Function,
                      apex_stiffness: float) -> None:
        """In-plane tangent block (+ apex_stiffness·C at the law's degenerate points: the
        Jacobian only) into the owned entries of `tangent`, ghosts updated."""
        n = self.rule.size
        tan = tangent.x.array[: 9 * n].reshape(n, 3, 3)
        for z, part in zip(self.zones, trial.parts):
            sel = slice(None) if z.idx is None else z.idx
            T = part.tangent
            for i, a in enumerate(IN_PLANE):
                for j, b in enumerate(IN_PLANE):
                    tan[sel, i, j] = T[:, a, b]
            weak = z.law.degenerate(part)
            if apex_stiffness > 0 and weak is not None and weak.any():
                at = np.flatnonzero(weak)
                tan[at if z.idx is None else z.idx[at]] += apex_stiffness * z.C
        tangent.x.scatter_forward()


class ZoneResponses:
    """The responses of one evaluation, one per zone (`parts`, in the order of
    `LawPoints.zones`); `merged` is their merge over all the owned quadrature points."""

    def __init__(self, points: LawPoints, parts: Sequence[Response]) -> None:
        self.points, self.parts = points, parts
        self.failed = int(sum(p.failed for p in parts))
        self._merged = None

    @property
    def merged(self) -> MergedResponse:
        """The zones' responses merged into arrays over all points (built once, on first access)."""
        if self._merged is None:
            self._merged = MergedResponse(self.points, self.parts)
        return self._merged


class MergedResponse:
    """The zones' responses merged over all owned quadrature points: stress, strain, tangent
    and the laws' per-point fields, by point.

    Fields are attributes too (``merged.eps_s``, ``merged.regime``); a field that some zone's
    law does not have is NaN on its points."""

    def __init__(self, points: LawPoints, parts: Sequence[Response]) -> None:
        self._points, self._parts = points, parts
        zones = points.zones
        idx, n = [z.idx for z in zones], points.rule.size
        self.stress = merge([{"s": p.stress} for p in parts], idx, n)["s"]
        self.strain = merge([{"s": p.strain} for p in parts], idx, n)["s"]
        self.fields = merge([z.law.fields(p) for z, p in zip(zones, parts)], idx, n)
        self.failed = int(sum(p.failed for p in parts))
        self._tangent = None

    @property
    def tangent(self) -> np.ndarray:
        """The laws' material dσ/dε (N, 4, 4) of every point (built on first access)."""
        if self._tangent is None:
            zones = self._points.zones
            tangents = [{"t": _material_tangent(z.law, p)} for z, p in zip(zones, self._parts)]
            self._tangent = merge(tangents, [z.idx for z in zones], self._points.rule.size)["t"]
        return self._tangent

    @property
    def long_wave_tangent(self) -> np.ndarray:
        """dσ/dε (N, 4, 4) with a nonlocal law's field following its source (ε̄ = εs: modes
        much longer than ℓ, `material.coupling.long_wave_tangent`); `tangent` where a zone's
        law is local.  Its acoustic tensor locates the bifurcation of the local law from the
        same state; `tangent`'s (ε̄ held) tells whether the gradient term keeps short waves
        stable."""
        if not self.has_nonlocal:
            return self.tangent
        out = self.tangent.copy()
        for z, part in zip(self._points.zones, self._parts):
            if _is_nonlocal(z.law) and part.coupling is not None:
                sel = slice(None) if z.idx is None else z.idx
                out[sel] = long_wave_tangent(out[sel], part.coupling)
        return out

    @property
    def has_nonlocal(self) -> bool:
        """Whether some zone's law is nonlocal (its response carries coupling blocks)."""
        return any(_is_nonlocal(z.law) for z in self._points.zones)

    def __getattr__(self, name: str) -> np.ndarray:
        fields = self.__dict__.get("fields", {})
        if name in fields:
            return fields[name]
        raise AttributeError(name)


def _is_nonlocal(law) -> bool:
    return getattr(law, "nonlocal_variable", None) is not None


def _material_tangent(law, response):
    """`Law.material_tangent`, or the response's tangent for a law without the method."""
    method = getattr(law, "material_tangent", None)
    return response.tangent if method is None else method(response)


def merge(dicts: Sequence[Mapping[str, npt.ArrayLike]], indices: Sequence[np.ndarray | None],
          n: int) -> dict[str, np.ndarray]:
    """{name: array over all n points} from per-zone dicts of arrays on `indices` (None: all)."""
    if len(dicts) == 1 and indices[0] is None:
        return dict(dicts[0])
    out = {}
    for d, idx in zip(dicts, indices):
        for k, v in d.items():
            v = np.asarray(v)
            if k not in out:
                out[k] = np.full((n,) + v.shape[1:], np.nan)
            out[k][idx] = v
    return out
