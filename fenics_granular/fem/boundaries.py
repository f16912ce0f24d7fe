"""Loading a part of the boundary: locate it, hold it, load it, measure the force on it.

The helpers below are the same on dolfinx 0.5 and 0.9, and they work under MPI as written
(every call is collective: call them on every rank, in the same order)::

    top = boundary_facets(mesh, lambda x: np.isclose(x[1], H))               # facets (local)
    pad = boundary_facets(mesh, lambda x: np.isclose(x[1], H) & (x[0] < B / 2))
    bc_bottom, _ = dirichlet_on(V, boundary_facets(mesh, lambda x: np.isclose(x[1], 0.0)))
    left = boundary_facets(mesh, lambda x: np.isclose(x[0], 0.0))
    bc_side, _ = dirichlet_on(V, left, component=0)                            # ux = 0 only
    pin, _ = dirichlet_at(V, (0.0, 0.0), component=0)                        # one vertex
    q, load = pressure_on(mesh, pad, 50e3)                                   # 50 kPa on the pad
    problem = PlasticityProblem(V, law, [bc_bottom, bc_side], [load])
    q.value = 80e3                                                           # between steps
    ...
    F = force_on(problem, bottom, 1)       # [N/m], > 0: the support pushes into the body

Signs: tension positive, SI units (m, Pa, N per metre of thickness in plane strain).
`pressure_on` pushes into the body for p > 0 (traction t = −p n, n the outward normal);
`force_on` is positive when what holds the facets pushes into the body (compression of the
support); `PlasticityProblem.reaction` is the force that the support exerts on the body along
+x or +y (the stress minus the applied loads), so ``force_on = −reaction`` on a part facing +x
or +y (a top platen) and ``+reaction`` on a part facing −x or −y (the bottom).

Facet taggings: UFL allows a single tag object per integral type in a form.  Every part loaded
here gets its own value in one `MeshTags` per mesh (all its local facets, 0 = not loaded), so
the measures of these helpers (and of `compression.lateral_pressure`) mix in any form of yours; two
of them on overlapping parts are refused by name.  The tractions of a `PlasticityProblem` may
mix taggings: measures on your own tags (``ufl.Measure("ds", subdomain_data=sample.facet_tags)``)
and on this one are merged into one tagging there (`merge_taggings`), overlaps included.

Time: `PlasticityProblem.solve(dt)` needs a step length even when nothing in the problem has a
time scale.  A rate-independent law (von Mises, the `rate-independent` granular variant, a law
of your own without viscosity) does not read dt: any dt > 0 gives the same answer, e.g.
dt = 1 per step (the "time" is then the step count).  A rate-dependent law reads the plastic
rates Δε/dt: choose dt = (strain increment of the step) / (the loading rate you mean), as the
demos do with an axial strain rate.

Newton at a loaded edge: where a footing's or a pad's edge first yields, a full Newton step can
overshoot and cycle (period 2, DIVERGED_MAX_IT at every step size); a backtracking line search
cures it: ``PlasticityProblem(..., petsc_options={"snes_linesearch_type": "bt"})``.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.mesh

from ..errors import ParameterError, require
from . import compat

Marker = Callable[[np.ndarray], np.ndarray]
XY = "xy"


class Supported(Protocol):
    """What `force_on` asks of a problem (a `PlasticityProblem`): its displacement space and
    the reaction of the support of some facets."""

    V: dolfinx.fem.FunctionSpace

    def reaction(self, facets: np.ndarray, component: int = 1) -> float:
        """The support's force [N/m] on the body along +x (0) or +y (1) at `facets`."""


def boundary_facets(mesh: dolfinx.mesh.Mesh, marker: Marker) -> np.ndarray:
    """Local indices of the exterior facets all of whose points satisfy `marker`.

    marker: x (3, N) coordinates [m] → bool (N,), e.g. ``lambda x: np.isclose(x[1], 0.0)``;
    refused when it is not callable, returns no boolean per point, or marks no facet on any
    rank."""
    require("marker", marker, callable(marker), "a function x (3, N) -> bool array (N,)")
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, mesh.topology.dim)
    probe = mesh.geometry.x[:2].T
    got = np.asarray(marker(probe))
    require("marker", marker, got.shape == (probe.shape[1],) and got.dtype == bool,
            f"a function returning one bool per point (it returned {got.dtype}, "
            f"shape {got.shape})")
    facets = dolfinx.mesh.locate_entities_boundary(mesh, fdim, marker)
    _require_found(mesh.comm, facets, "marker", marker)
    return facets


def dirichlet_on(V: dolfinx.fem.FunctionSpace, facets: np.ndarray,
                 value: float | Sequence[float] = 0.0, component: int | None = None
                 ) -> tuple[object, dolfinx.fem.Constant]:
    """A Dirichlet condition on `facets` → (bc, constant); change ``constant.value`` [m] between
    steps (the problem's predictor follows it).

    component: 0 (ux), 1 (uy) or None (both: `value` a scalar for both or a pair [m])."""
    mesh = V.mesh
    facets = _checked_facets(mesh, facets)
    return _dirichlet(V, mesh.topology.dim - 1, facets, value, component)


def dirichlet_at(V: dolfinx.fem.FunctionSpace, point: Sequence[float],
                 value: float | Sequence[float] = 0.0, component: int | None = None
                 ) -> tuple[object, dolfinx.fem.Constant]:
    """A Dirichlet condition at the boundary vertex at `point` (x, y) [m] → (bc, constant), e.g.
    ``dirichlet_at(V, (0.0, 0.0), component=0)`` pins a smooth platen's corner in x (what
    `platen_bcs` does on a rectangle).  Refused when no mesh vertex lies at `point` on any rank.

    component, value: as in `dirichlet_on`."""
    mesh = V.mesh
    ok = np.shape(point) == (2,) and np.isfinite(point).all()
    require("point", point, ok, "two finite coordinates (x, y) [m]")
    x0, y0 = (float(c) for c in point)
    vertices = dolfinx.mesh.locate_entities_boundary(
        mesh, 0, lambda x: np.isclose(x[0], x0) & np.isclose(x[1], y0))
    if mesh.comm.allreduce(len(vertices)) == 0:
        raise ParameterError(f"point = {tuple(point)!r} is not a boundary vertex of the mesh (on "
                             "any rank); expected the coordinates [m] of a mesh vertex on the "
                             "boundary (e.g. a corner of your gmsh geometry)")
    return _dirichlet(V, 0, vertices, value, component)


def _dirichlet(V, dim, entities, value, component):
    """The bc and its Constant on the `dim`-entities `entities` (checked by the callers)."""
    mesh = V.mesh
    if component is None:
        gdim = mesh.geometry.dim
        vec = np.full(gdim, value, dtype=float) if np.ndim(value) == 0 else np.asarray(value)
        require("value", value, vec.shape == (gdim,) and np.isfinite(vec).all(),
                f"a finite number or {gdim} finite numbers [m]")
        constant = dolfinx.fem.Constant(mesh, np.array(vec, dtype=PETSc.ScalarType))
        dofs = dolfinx.fem.locate_dofs_topological(V, dim, entities)
        return dolfinx.fem.dirichletbc(constant, dofs, V), constant
    require("component", component, component in range(mesh.geometry.dim),
            "0 (x), 1 (y) or None (all)")
    require("value", value, np.ndim(value) == 0 and np.isfinite(value), "a finite number [m]")
    constant = dolfinx.fem.Constant(mesh, PETSc.ScalarType(value))
    dofs = dolfinx.fem.locate_dofs_topological(V.sub(component), dim, entities)
    return dolfinx.fem.dirichletbc(constant, dofs, V.sub(component)), constant


def boundary_measure(mesh: dolfinx.mesh.Mesh, facets: np.ndarray) -> ufl.Measure:
    """ds restricted to `facets`, on the mesh's one load tagging (see the module docstring)."""
    tagging = _LoadTags.of(mesh)
    tag = tagging.part(_checked_facets(mesh, facets))
    return ufl.Measure("ds", domain=mesh, subdomain_data=tagging.tags)(tag)


def traction_on(mesh: dolfinx.mesh.Mesh, facets: np.ndarray, traction: Sequence[float]
                ) -> tuple[dolfinx.fem.Constant, tuple[ufl.core.expr.Expr, ufl.Measure]]:
    """A uniform traction vector [Pa] (force per area the surroundings put on the body) on
    `facets` → (constant, (t, ds)); the pair goes into `PlasticityProblem(tractions=[...])`,
    ``constant.value = [tx, ty]`` changes it between steps."""
    gdim = mesh.geometry.dim
    ok = np.shape(traction) == (gdim,) and np.isfinite(traction).all()
    require("traction", traction, ok, f"{gdim} finite numbers [Pa]")
    t = dolfinx.fem.Constant(mesh, np.array(traction, dtype=PETSc.ScalarType))
    return t, (t, boundary_measure(mesh, facets))


def pressure_on(mesh: dolfinx.mesh.Mesh, facets: np.ndarray, pressure: float
                ) -> tuple[dolfinx.fem.Constant, tuple[ufl.core.expr.Expr, ufl.Measure]]:
    """A uniform normal pressure [Pa] on `facets`, pushing into the body for p > 0 (t = −p n)
    → (constant, (t, ds)); ``constant.value = p`` changes it between steps."""
    ok = np.ndim(pressure) == 0 and np.isfinite(pressure)
    require("pressure", pressure, ok, "a finite number [Pa]")
    p = dolfinx.fem.Constant(mesh, PETSc.ScalarType(pressure))
    return p, (-p * ufl.FacetNormal(mesh), boundary_measure(mesh, facets))


def force_on(problem: Supported, facets: np.ndarray, component: int) -> float:
    """The force [N per m of thickness] along x (0) or y (1) with which whatever holds `facets`
    (a support, a platen, a rigid footing: Dirichlet dofs) pushes into the body; > 0 in
    compression, < 0 when it pulls.  Summed over ranks.

    The facets must face +x/−x (component 0) or +y/−y (component 1) on the whole: their mean
    outward normal gives the sense of "into" (−reaction on a part facing +e, +reaction on a
    part facing −e).  On facets loaded by a traction it is ≈ 0: the load there is the
    traction's own resultant."""
    require("component", component, component in (0, 1), "0 (x) or 1 (y)")
    facets = _checked_facets(problem.V.mesh, facets)
    n = _mean_outward_normal(problem.V.mesh, facets)
    if abs(n[component]) <= abs(n[1 - component]):
        axis = XY[component]
        raise ParameterError(
            f"facets face {_rounded(n)} on the whole (mean outward normal), not ±{axis}: the force "
            f"into the body along {axis} is not defined; expected a part facing ±{axis} (or use "
            f"problem.reaction(facets, {component}), the support's force on the body along "
            f"+{axis})")
    return -float(np.sign(n[component])) * problem.reaction(facets, component)


def boundary_indicator(V: dolfinx.fem.FunctionSpace, facets: np.ndarray, component: int
                       ) -> dolfinx.fem.Function:
    """Function of V equal to 1 in `component` at every dof on `facets`, 0 elsewhere, on every
    rank (a dof can sit on a rank that does not hold the facet: summed over ranks first)."""
    w = dolfinx.fem.Function(V)
    fdim = V.mesh.topology.dim - 1
    dofs = dolfinx.fem.locate_dofs_topological(V.sub(component), fdim, facets)
    w.x.array[dofs] = 1.0
    vec = compat.petsc_vec(w)
    vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    with vec.localForm() as loc:
        loc.array[:] = loc.array > 0
    vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
    return w


def merge_taggings(tractions: Sequence[tuple]) -> list[tuple]:
    """The (traction, measure) pairs with every exterior-facet measure moved onto one tagging,
    when they use more than one (else unchanged).  Each facet gets the number of the set of
    measures it belongs to, a measure the tuple of the numbers that contain it, so overlapping
    parts keep every load.  Collective (the numbering is agreed over the ranks)."""
    measures = [m for _, ds in tractions for m in _measures(ds)]
    datas = list({id(m.subdomain_data()): m.subdomain_data() for m in measures
                  if m.subdomain_data() is not None}.values())
    if len(datas) <= 1:
        return list(tractions)
    domain = measures[0].ufl_domain()
    mesh = domain.ufl_cargo()                        # the C++ mesh: topology and comm
    keys = list(dict.fromkeys((id(m.subdomain_data()), _ids(m)) for m in measures
                              if m.subdomain_data() is not None and _ids(m) is not None))
    by_id = {id(d): d for d in datas}
    n = _num_facets(mesh)
    member = np.zeros((n, len(keys)), dtype=bool)
    for k, (data, ids) in enumerate(keys):
        member[np.concatenate([by_id[data].find(i) for i in ids]), k] = True
    local = {tuple(row) for row in np.unique(member, axis=0) if row.any()}
    signatures = sorted(set().union(*mesh.comm.allgather(local)))
    number = {sig: i + 1 for i, sig in enumerate(signatures)}
    values = np.array([number.get(tuple(row), 0) for row in member], dtype=np.int32)
    tags = compat.domain_meshtags(domain, mesh.topology.dim - 1, np.arange(n), values)
    unused = len(signatures) + 1                     # a part with no facet on any rank

    def moved(m):
        if m.subdomain_data() is None:
            return m
        ids = _ids(m)
        if ids is None:                              # "everywhere" on the old tagging
            return m.reconstruct(subdomain_data=tags)
        k = keys.index((id(m.subdomain_data()), ids))
        new = tuple(number[sig] for sig in signatures if sig[k]) or (unused,)
        return m.reconstruct(subdomain_id=new, subdomain_data=tags)

    out = []
    for t, ds in tractions:
        parts = [moved(m) for m in _measures(ds)]
        out.append((t, sum(parts[1:], parts[0]) if len(parts) > 1 else parts[0]))
    return out


def _measures(ds):
    """The measures of a `ufl.Measure` or a sum of them (ds(1) + ds(2))."""
    return list(ds._measures) if isinstance(ds, ufl.measure.MeasureSum) else [ds]


def _ids(m):
    """The subdomain ids of measure `m` as a tuple, None for "everywhere" / "otherwise"."""
    sid = m.subdomain_id()
    if isinstance(sid, str):
        return None
    return tuple(sid) if isinstance(sid, tuple) else (sid,)


def _num_facets(mesh):
    """Local facets (owned and ghost)."""
    fdim = mesh.topology.dim - 1
    mesh.topology.create_entities(fdim)
    imap = mesh.topology.index_map(fdim)
    return imap.size_local + imap.num_ghosts


# -- the facets, checked and tagged -----------------------------------------------------------
def _require_found(comm, facets, name, value):
    if comm.allreduce(len(facets)) == 0:
        raise ParameterError(f"{name} = {value!r} marks no boundary facet (on any rank); "
                             "expected a function true on a part of the boundary (compare "
                             "coordinates with np.isclose: a float equality misses)")


def _checked_facets(mesh, facets):
    """`facets` as sorted unique int32 local facet indices, refused when out of range, or empty
    on every rank."""
    arr = np.asarray(facets)
    n = _num_facets(mesh)
    ok = arr.ndim == 1 and (arr.size == 0 or (np.issubdtype(arr.dtype, np.integer)
                                              and arr.min() >= 0 and arr.max() < n))
    if mesh.comm.allreduce(0 if ok else 1):
        small = not ok and arr.size <= 6
        shown = arr.tolist() if small else f"array of shape {arr.shape}, dtype {arr.dtype}"
        raise ParameterError(f"facets = {shown} is not allowed (on some rank); expected local "
                             f"facet indices in [0, {n}) as from boundary_facets or "
                             "sample.facets(name)")
    _require_found(mesh.comm, arr, "facets", "[] on every rank")
    return np.unique(arr.astype(np.int32))


def _mean_outward_normal(mesh, facets):
    """∫ n ds / ∫ ds over `facets` (summed over ranks), on a tagging of its own; kept on the
    mesh per set of facets (a load loop asks every step, and each ask compiles three forms)."""
    cache = mesh.__dict__.setdefault("_fenics_granular_normals", {})
    # the key names the facets of every rank: each rank then hits or misses alike (the miss
    # is collective), and a rank with no facet here cannot mistake one part for another
    key = tuple(mesh.comm.allgather(hash(np.asarray(facets).tobytes())))
    if key not in cache:
        cache[key] = _integrate_normal(mesh, facets)
    return cache[key]


def _integrate_normal(mesh, facets):
    ones = np.ones(len(facets), dtype=np.int32)
    tags = dolfinx.mesh.meshtags(mesh, mesh.topology.dim - 1, facets, ones)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=tags)(1)
    n = ufl.FacetNormal(mesh)
    integrands = (n[0], n[1], 1.0 + 0 * n[0])
    parts = [dolfinx.fem.assemble_scalar(dolfinx.fem.form(f * ds)) for f in integrands]
    nx, ny, length = mesh.comm.allreduce(np.array(parts, dtype=float))
    return np.array([nx, ny]) / length


def _rounded(n):
    return "(" + ", ".join(f"{v:.3g}" for v in n) + ")"


class _LoadTags:
    """The one facet tagging of a mesh's loaded parts: a MeshTags over every local facet (value
    0), whose values are set in place when a part is loaded (a part keeps its value; forms
    compiled earlier are unaffected, as their integration domains are fixed then)."""

    def __init__(self, mesh):
        n = _num_facets(mesh)
        self.comm = mesh.comm
        indices, values = np.arange(n, dtype=np.int32), np.zeros(n, dtype=np.int32)
        self.tags = dolfinx.mesh.meshtags(mesh, mesh.topology.dim - 1, indices, values)
        self.parts = 0

    @staticmethod
    def of(mesh):
        """The mesh's tagging (made on first use, kept on the mesh object)."""
        if getattr(mesh, "_fenics_granular_load_tags", None) is None:
            mesh._fenics_granular_load_tags = _LoadTags(mesh)
        return mesh._fenics_granular_load_tags

    def part(self, facets):
        """The tag of `facets`: an existing part's when they are exactly that part (on every
        rank), else a new one; refused when they overlap a part without being it."""
        values = self.tags.values
        codes = self.comm.allgather(self._code(values, facets))
        known = {c for c in codes if c > 0}
        if not known and -1 not in codes:
            self.parts += 1
            compat.set_tag_values(self.tags, facets, self.parts)
            return self.parts
        k = known.pop() if len(known) == 1 else -1
        here = self._code(values, facets) == k or (len(facets) == 0 and not (values == k).any())
        if -1 in codes or not self.comm.allreduce(int(k > 0 and here), op=MPI.MIN):
            raise ParameterError(
                "facets overlap a part that is loaded already (a traction or pressure on this "
                "mesh) without being that part: a facet carries one load; expected disjoint "
                "parts (load the overlap as a part of its own, or add the loads into one traction)")
        return k

    @staticmethod
    def _code(values, facets):
        """0: no facet tagged yet (or none here); k: exactly the facets of part k here; −1: else."""
        held = np.unique(values[facets])
        if not held.any():
            return 0
        k = int(held[0])
        return k if len(held) == 1 and np.count_nonzero(values == k) == len(facets) else -1
