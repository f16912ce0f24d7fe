"""Every dolfinx 0.5.2 (Debian 12) ↔ 0.9.0 (Debian 13) difference the plugin meets, and no other.

The rest of `fenics_granular.fem` calls only these helpers for the points below, so a dolfinx
upgrade touches this file alone:

- element/space creation: ufl ``FiniteElement/VectorElement("Quadrature", ..., quad_scheme=)``
  + ``fem.FunctionSpace`` (0.5) vs ``basix.ufl.element/quadrature_element`` +
  ``fem.functionspace`` (0.9);
- ``Expression.eval(cells)`` (0.5) vs ``Expression.eval(mesh, cells)`` (0.9);
- ``Function.vector`` (0.5) vs ``Function.x.petsc_vec`` (0.9);
- ``apply_lifting/set_bc(..., scale=)`` (0.5) vs ``(..., alpha=)`` (0.9);
- the basix cell of a mesh, the cell→dof array of a space (AdjacencyList vs 2D array);
- ``gmshio`` and ``XDMFFile`` imports;
- the cell diameters (``cpp.mesh.h(mesh, ...)`` vs ``Mesh.h``); MeshTags values (writable in
  0.5, read-only in 0.9: `set_tag_values`);
- what ufl raises on a value that is not an expression (``UFLException`` in 2022.2,
  ``ValueError`` later).
"""
from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

import dolfinx
import dolfinx.fem
import dolfinx.fem.petsc  # noqa: F401  (not imported by `import dolfinx` in 0.5)
import ufl

VERSION = tuple(int(v) for v in dolfinx.__version__.split(".")[:2])
NEW = VERSION >= (0, 7)  # basix.ufl elements, functionspace(), petsc_vec, alpha=

if NEW:
    import basix.ufl

from dolfinx.io import XDMFFile, gmshio  # noqa: E402,F401  (same path in both)

if TYPE_CHECKING:
    import numpy.typing as npt
    from petsc4py import PETSc

    import basix

# the classes of a Dirichlet condition, a compiled form and mesh tags, for type hints
# (renamed in 0.7)
DirichletBC = dolfinx.fem.DirichletBC if NEW else dolfinx.fem.DirichletBCMetaClass
Form = dolfinx.fem.Form if NEW else dolfinx.fem.FormMetaClass
MeshTags = dolfinx.mesh.MeshTags if NEW else dolfinx.mesh.MeshTagsMetaClass
_ufl_log = getattr(ufl, "log", None)
UFL_ERRORS = (ValueError, TypeError) + (
    (_ufl_log.UFLException,) if hasattr(_ufl_log, "UFLException") else ())


# where setuptools' distutils lives: it logs on the root logger itself (`logging.getLogger()`)
_BUILD_TOOLS = tuple(f"{os.sep}{name}{os.sep}" for name in ("setuptools", "distutils"))


class _QuietJit(logging.Filter):
    """Drops the compiler's INFO lines and nothing else: on a cold JIT cache cffi builds ffcx's
    C code through setuptools, whose distutils logs every gcc command line at INFO on the root
    logger (and lowers its level meanwhile). A user's own records on the root logger pass."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno >= logging.WARNING or not any(
            part in record.pathname for part in _BUILD_TOOLS)


if not any(isinstance(f, _QuietJit) for f in logging.getLogger().filters):
    logging.getLogger().addFilter(_QuietJit())


def domain_meshtags(domain: ufl.Mesh, dim: int, indices: np.ndarray, values: np.ndarray
                    ) -> MeshTags:
    """Integer MeshTags on the mesh of a UFL domain (`measure.ufl_domain()`), whose cargo is the
    C++ mesh in both versions: the C++ tags with UFL's `ufl_id` (0.5), wrapped in the Python
    class (0.9)."""
    indices, values = np.asarray(indices, dtype=np.int32), np.asarray(values, dtype=np.int32)
    if NEW:       # 0.9's C++ tags hold the topology, not the mesh
        cpp = dolfinx.cpp.mesh.MeshTags_int32(domain.ufl_cargo().topology, dim, indices, values)
        return dolfinx.mesh.MeshTags(cpp)
    return dolfinx.cpp.mesh.MeshTags_int32(domain.ufl_cargo(), dim, indices, values)


def set_tag_values(tags: MeshTags, entities: np.ndarray, value: int) -> None:
    """tags.values[entities] = value, keeping the same tags object (forms that hold it see the
    new values): in place in 0.5; 0.9's values are read-only, so the C++ tags are rebuilt
    under the same Python object."""
    if not NEW:
        tags.values[entities] = value
        return
    values = tags.values.copy()
    values[entities] = value
    cpp = tags._cpp_object
    tags._cpp_object = type(cpp)(cpp.topology, cpp.dim, cpp.indices, values)


def basix_cell(mesh: dolfinx.mesh.Mesh) -> basix.CellType:
    """The basix.CellType of the mesh cells."""
    if NEW:
        return mesh.basix_cell()
    import basix
    return basix.cell.string_to_type(mesh.topology.cell_name())


def lagrange_space(mesh: dolfinx.mesh.Mesh, degree: int, shape: tuple[int, ...] = (),
                   family: str = "Lagrange") -> dolfinx.fem.FunctionSpace:
    """Continuous Lagrange (family "Lagrange") or discontinuous ("DG") space, scalar or `shape`."""
    if NEW:
        el = basix.ufl.element("Lagrange", mesh.basix_cell(), degree, shape=shape or None,
                               discontinuous=(family == "DG"))
        return dolfinx.fem.functionspace(mesh, el)
    cell = mesh.ufl_cell()
    if shape:
        el = ufl.VectorElement(family, cell, degree, dim=shape[0])
    else:
        el = ufl.FiniteElement(family, cell, degree)
    return dolfinx.fem.FunctionSpace(mesh, el)


def quadrature_space(mesh: dolfinx.mesh.Mesh, degree: int, ncomp: int = 1
                     ) -> dolfinx.fem.FunctionSpace:
    """Quadrature space of `ncomp` components per point at the "default" rule of `degree`.

    ncomp > 1 is always a *vector* element: a (4, 4) TensorElement is silently symmetric in 0.5."""
    if NEW:
        el = basix.ufl.quadrature_element(mesh.basix_cell(),
                                          value_shape=(ncomp,) if ncomp > 1 else (),
                                          scheme="default", degree=degree)
        return dolfinx.fem.functionspace(mesh, el)
    cell = mesh.ufl_cell()
    if ncomp > 1:
        el = ufl.VectorElement("Quadrature", cell, degree, dim=ncomp, quad_scheme="default")
    else:
        el = ufl.FiniteElement("Quadrature", cell, degree, quad_scheme="default")
    return dolfinx.fem.FunctionSpace(mesh, el)


def element_degree(V: dolfinx.fem.FunctionSpace) -> int:
    """Polynomial degree of the element of space V."""
    deg = V.ufl_element().degree
    return deg if isinstance(deg, int) else deg()


def eval_expression(expr: dolfinx.fem.Expression, mesh: dolfinx.mesh.Mesh, cells: npt.ArrayLike
                    ) -> np.ndarray:
    """Evaluate a compiled `dolfinx.fem.Expression` on `cells` → (len(cells), n_points·n_comp)."""
    cells = np.asarray(cells, dtype=np.int32)
    if NEW:
        return expr.eval(mesh, cells)
    return expr.eval(cells)


def petsc_vec(f: dolfinx.fem.Function) -> PETSc.Vec:
    """The PETSc Vec sharing memory with Function `f` (ghosted)."""
    return f.x.petsc_vec if NEW else f.vector


def apply_lifting(b: PETSc.Vec, forms: Sequence[Form], bcs: Sequence[Sequence[DirichletBC]],
                  x0: Sequence[PETSc.Vec], alpha: float) -> None:
    """dolfinx's apply_lifting with the scale factor alpha (`scale=` in 0.5, `alpha=` in 0.9)."""
    dolfinx.fem.petsc.apply_lifting(b, forms, bcs, x0=x0, **{"alpha" if NEW else "scale": alpha})


def set_bc(b: PETSc.Vec, bcs: Sequence[DirichletBC], x0: PETSc.Vec | None = None,
           alpha: float = 1.0) -> None:
    """dolfinx's set_bc with the scale factor alpha (`scale=` in 0.5, `alpha=` in 0.9)."""
    dolfinx.fem.petsc.set_bc(b, bcs, x0, **{"alpha" if NEW else "scale": alpha})


def cell_dofs(V: dolfinx.fem.FunctionSpace) -> np.ndarray:
    """(n_cells_local, dofs_per_cell) array of the (unblocked) dofs of every local cell."""
    lst = V.dofmap.list
    if isinstance(lst, np.ndarray):
        return lst
    return lst.array.reshape(-1, V.dofmap.dof_layout.num_dofs)


def num_owned_cells(mesh: dolfinx.mesh.Mesh) -> int:
    """The number of cells this rank owns (no ghosts)."""
    return mesh.topology.index_map(mesh.topology.dim).size_local


def num_local_cells(mesh: dolfinx.mesh.Mesh) -> int:
    """The number of cells on this rank, owned and ghosts."""
    im = mesh.topology.index_map(mesh.topology.dim)
    return im.size_local + im.num_ghosts


def geometry_dofs(mesh: dolfinx.mesh.Mesh) -> np.ndarray:
    """(n_cells_local, nodes_per_cell) array of geometry node indices into mesh.geometry.x."""
    dm = mesh.geometry.dofmap
    if isinstance(dm, np.ndarray):
        return dm
    return dm.array.reshape(dm.num_nodes, -1)


def cell_diameters(mesh: dolfinx.mesh.Mesh, cells: npt.ArrayLike) -> np.ndarray:
    """Largest vertex distance [m] of each of `cells` (dolfinx's h)."""
    cells = np.asarray(cells, dtype=np.int32)
    dim = mesh.topology.dim
    if NEW:
        return mesh.h(dim, cells)
    return dolfinx.cpp.mesh.h(mesh._mesh, dim, cells)


def model_to_mesh(model, comm, rank: int, gdim: int, graph_partitioner=None):
    """``gmshio.model_to_mesh`` with a cell partitioner built from `graph_partitioner` (a
    dolfinx graph partitioner, e.g. `fem.partition.graph_partitioner`; None: dolfinx's own)
    and the version's default ghost mode: shared facets in 0.5, none in 0.9 (0.5's
    ``model_to_mesh`` takes no partitioner: its ``create_mesh`` gets it for the call)."""
    import functools

    import dolfinx.mesh

    if graph_partitioner is None:
        return gmshio.model_to_mesh(model, comm, rank, gdim=gdim)
    if NEW:
        cells = dolfinx.mesh.create_cell_partitioner(graph_partitioner, dolfinx.mesh.GhostMode.none)
        return gmshio.model_to_mesh(model, comm, rank, gdim=gdim, partitioner=cells)
    cells = dolfinx.mesh.create_cell_partitioner(graph_partitioner)
    create = gmshio.create_mesh
    gmshio.create_mesh = functools.partial(create, partitioner=cells)
    try:
        return gmshio.model_to_mesh(model, comm, rank, gdim=gdim)
    finally:
        gmshio.create_mesh = create
