"""What `PlasticityProblem` accepts, checked before (or right after) anything is built.

Each refusal is a `ParameterError` naming the argument, its value and what is expected, as
everywhere in the plugin.  Checks of per-rank data (an initial-stress array, the laws' answer
at the owned points) are collective: every rank raises the same error, so a bad point on one
rank cannot leave the others waiting in the next MPI call.
"""
from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
import ufl
import ufl.measure
from mpi4py import MPI

import dolfinx.mesh

from ..errors import LockingWarning, ParameterError, require
from . import compat
from .boundaries import merge_taggings

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Sequence

    import numpy.typing as npt
    from petsc4py import PETSc

    import dolfinx.fem

MANDEL_ROW = "Mandel [xx, yy, zz, sqrt2*xy] in Pa"


def check_space(V: dolfinx.fem.FunctionSpace) -> None:
    """A 2D mesh (plane strain: the strain has no z-gradients) and a 2-vector space on it."""
    mesh = V.mesh
    dims = (mesh.geometry.dim, mesh.topology.dim)
    require("mesh (geometry, topology) dimension", dims, dims == (2, 2),
            "(2, 2): the plugin solves plane strain on a 2D mesh (read a gmsh model with gdim=2, "
            "as fem.mesh.from_gmsh does, or drop the z coordinate)")
    shape = ufl.shape(ufl.TestFunction(V))
    require("V value shape", shape, shape == (2,),
            "(2,): a vector Lagrange space of the displacement [m] (fem.displacement_space)")
    if compat.element_degree(V) == 1 and mesh.topology.cell_type == dolfinx.mesh.CellType.triangle:
        # plastic flow ties εv to εs at every Gauss point: about as many constraints as P1 dofs
        warnings.warn("V of degree 1 on triangles locks under plastic flow (the collapse load "
                      "comes out too high: Prandtl's punch +15 % where P2 gives +1 %); use degree "
                      "2, the default of fem.displacement_space",
                      LockingWarning, stacklevel=3)


def check_loads(tractions: Iterable, body_force) -> list:
    """The (traction, measure) pairs as a list; every traction [Pa] and the body force [N/m³]
    must be UFL 2-vectors (a `dolfinx.fem.Constant` of shape (2,) can change between steps)."""
    tractions = list(tractions)
    for k, item in enumerate(tractions):
        ok = (isinstance(item, (tuple, list)) and len(item) == 2 and _is_2vector(item[0])
              and isinstance(item[1], (ufl.Measure, ufl.measure.MeasureSum)))    # ds(1) + ds(2) too
        require(f"tractions[{k}]", item, ok, "a (traction, measure) pair: a UFL 2-vector [Pa] "
                "(ufl.as_vector, or a Constant of shape (2,)) and a ufl.Measure such as ds(tag)")
    if body_force is not None:
        require("body_force", body_force, _is_2vector(body_force), "a UFL 2-vector [N/m^3] or None")
    return merge_taggings(tractions)              # a form takes one facet tagging: merge theirs


def check_bcs(bcs) -> list:
    """The Dirichlet conditions as a list (one condition alone is taken as a list of one)."""
    if isinstance(bcs, compat.DirichletBC):
        return [bcs]
    try:
        bcs = list(bcs)
    except TypeError:
        bcs = [bcs]
    for k, bc in enumerate(bcs):
        require(f"bcs[{k}]", bc, isinstance(bc, compat.DirichletBC),
                "a dolfinx DirichletBC on V (dolfinx.fem.dirichletbc)")
    return bcs


def check_zones(comm: MPI.Comm, zones: Iterable, n_local: int) -> list:
    """[(cells, law), ...] with integer local cell indices 0 <= c < `n_local` (owned and ghost
    cells of this rank: a negative index would silently pick cells from the end)."""
    out = []
    for k, item in enumerate(zones):
        ok = isinstance(item, (tuple, list)) and len(item) == 2
        _require_all(comm, f"zones[{k}]", item, ok, "a (local cell indices, law) pair")
        cells = np.asarray(item[0])
        whole = cells.size == 0 or np.issubdtype(cells.dtype, np.integer) or (
            np.issubdtype(cells.dtype, np.floating) and np.all(cells == np.round(cells)))
        # what the message shows
        bad = cells[(cells < 0) | (cells >= n_local)] if whole else cells
        _require_all(comm, f"zones[{k}] cells", _sample(bad), bad.size == 0,
                     f"integer local cell indices in [0, {n_local}) (owned and ghost cells of "
                     "this rank)")
        out.append((cells.astype(np.int64), item[1]))
    return out


def _sample(values: np.ndarray):
    return values.ravel()[:5].tolist()


def _is_2vector(expr) -> bool:
    try:
        return ufl.shape(ufl.as_ufl(expr)) == (2,)
    except compat.UFL_ERRORS:
        return False


def initial_stress(comm: MPI.Comm, s0: npt.ArrayLike | Callable | None, coordinates: np.ndarray
                   ) -> np.ndarray | None:
    """`s0` as one Mandel row or one row per owned point (a callable is called on the points'
    coordinates (N, 2) [m]); finite everywhere."""
    if s0 is None:
        return None
    if callable(s0):
        s0 = s0(coordinates)
    s0 = np.asarray(s0, dtype=float)
    n = len(coordinates)
    _require_all(comm, "initial_stress shape", s0.shape, s0.shape in ((4,), (n, 4)),
                 f"(4,) or ({n}, 4): {MANDEL_ROW}")
    bad = ~np.isfinite(np.atleast_2d(s0)).all(axis=1)
    _require_all(comm, "initial_stress", _first(s0, bad), not bad.any(),
                 f"finite rows ({MANDEL_ROW})")
    return s0


def check_admissible(comm: MPI.Comm, given: np.ndarray, returned: np.ndarray,
                     coordinates: np.ndarray) -> None:
    """Refuse an initial stress outside the laws' elastic domain: a zero-strain step from it
    (`returned`, the laws' answer) must give it back.  An inadmissible start would be returned
    to the yield surface inside the first step, as a jump no load caused."""
    scale = comm.allreduce(float(np.abs(given).max(initial=0.0)), op=MPI.MAX)
    off = np.abs(returned - given).max(axis=1, initial=0.0) > 1e-9 * max(scale, 1.0)
    count = comm.allreduce(int(off.sum()))
    if count:
        total = comm.allreduce(len(given))
        at = np.flatnonzero(off)[:1]
        mine = None
        if len(at):
            mine = (coordinates[at[0]].tolist(), given[at[0]].tolist(), returned[at[0]].tolist())
        where, s, r = next(e for e in comm.allgather(mine) if e is not None)
        raise ParameterError(
            f"initial_stress = {_row(s)} Pa at x = ({where[0]:.4g}, {where[1]:.4g}) m is not "
            "allowed: it is outside the elastic domain of its law (a zero-strain step returns it "
            f"to {_row(r)} Pa; {count} of {total} Gauss points are outside); expected a stress "
            "on or inside the yield surface, e.g. compressive for a cohesionless cone")


def check_boundary_data(data: Sequence[PETSc.Vec]) -> None:
    """Refuse non-finite boundary data before a step: (g, f) of `predictor.BoundaryData` — the
    Dirichlet values and the external load vector.  Their norms are global, so every rank
    raises together; a NaN there would otherwise surface as DIVERGED_FNORM_NAN at every step
    size and be cut back as if Newton had failed."""
    kinds = (("Dirichlet values", "m"), ("loads (tractions, body force)", "N/m"))
    for (name, unit), v in zip(kinds, data):
        norm = v.norm()
        require(f"norm of the {name}", norm, np.isfinite(norm),
                f"a finite number ({unit}): a NaN or inf was set in a DirichletBC's value or a "
                "load")


def _require_all(comm: MPI.Comm, name: str, value, ok: bool, allowed: str) -> None:
    """`require` on every rank if it fails on any: the local value, or a note that it was
    another rank's."""
    if comm.allreduce(0 if ok else 1):
        require(name, value if not ok else "(refused on another rank)", False, allowed)


def _first(s0: np.ndarray, bad: np.ndarray):
    rows = np.atleast_2d(s0)
    return rows[np.flatnonzero(bad)[0]].tolist() if bad.any() else None


def _row(values) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"
