"""The pieces of a compression test on a rectangular sample: its refinement zones (`Disc`,
`Box`), its weak zone (`cells_in_disc`), the platens (`platen_bcs`, displacement control) and
the lateral pressure — beside the generic meshing of `fem.mesh`, which they use.

Sign conventions: tension positive; the top displacement is negative in compression; a
confining pressure is positive (traction t = −p n on the lateral faces).

Imperfections: the mesh stays homogeneous; a scene marks a weak zone with `cells_in_disc`
(local cell indices whose midpoint lies in a disc) and hands `PlasticityProblem` a second
`Material` for those cells.  ``rectangle_sample(..., refine=Disc(...))`` puts smaller elements
in the same disc (or a `Box`) so the band nucleus is resolved::

    sample = rectangle_sample(0.08, 0.14, h=2e-3, refine=Disc((0.0, 0.07), 0.01, 0.5e-3))
    weak = cells_in_disc(sample.mesh, (0.0, 0.07), 0.005)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import ufl
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.mesh

from ..errors import require_positive
from . import compat
from .boundaries import boundary_measure
from .mesh import BOTTOM, LEFT, RIGHT, TOP

if TYPE_CHECKING:
    from collections.abc import Sequence

    from .mesh import TaggedMesh


@dataclass(frozen=True)
class Disc:
    """Refinement zone: element size `h` [m] inside the disc (centre (x, y) [m], radius [m]),
    growing linearly to the global size over another `radius`."""

    center: tuple
    radius: float
    h: float

    def size_field(self, field) -> int:
        """The gmsh size field of the disc (a Ball) in `field` (gmsh.model.mesh.field)."""
        require_positive("refine.radius", self.radius)
        fid = field.add("Ball")
        field.setNumber(fid, "Radius", self.radius)
        field.setNumber(fid, "Thickness", self.radius)
        field.setNumber(fid, "XCenter", self.center[0])
        field.setNumber(fid, "YCenter", self.center[1])
        return fid


@dataclass(frozen=True)
class Box:
    """Refinement zone: element size `h` [m] inside [x0, x1] × [y0, y1] [m]."""

    x0: float
    x1: float
    y0: float
    y1: float
    h: float

    def size_field(self, field) -> int:
        """The gmsh size field of the box in `field` (gmsh.model.mesh.field)."""
        fid = field.add("Box")
        for key, val in (("XMin", self.x0), ("XMax", self.x1), ("YMin", self.y0),
                         ("YMax", self.y1)):
            field.setNumber(fid, key, val)
        field.setNumber(fid, "Thickness", max(self.x1 - self.x0, self.y1 - self.y0))
        return fid


def cells_in_disc(mesh: dolfinx.mesh.Mesh, center: Sequence[float], radius: float,
                  include_ghosts: bool = True) -> np.ndarray:
    """Local indices of the cells whose midpoint lies in the disc (centre [m], radius [m])."""
    from dolfinx.mesh import compute_midpoints

    n = compat.num_local_cells(mesh) if include_ghosts else compat.num_owned_cells(mesh)
    cells = np.arange(n, dtype=np.int32)
    mid = compute_midpoints(mesh, mesh.topology.dim, cells)
    d2 = (mid[:, 0] - center[0]) ** 2 + (mid[:, 1] - center[1]) ** 2
    return cells[d2 <= radius ** 2]


@dataclass
class Platens:
    """The Dirichlet conditions of both platens; set `top.value` [m] (uy of the top, < 0 in
    compression) before each solve."""

    bcs: list
    top: dolfinx.fem.Constant
    top_facets: np.ndarray
    bottom_facets: np.ndarray


def platen_bcs(V: dolfinx.fem.FunctionSpace, sample: TaggedMesh, rough: bool = False
               ) -> Platens:
    """Bottom platen uy = 0, top platen uy = `top` (a Constant, initially 0).

    smooth (default): the platens only fix uy; the corner (0, 0) is pinned in x to remove the
    rigid translation.  rough: ux = 0 on both platens as well (no slip)."""
    mesh = V.mesh
    fdim = mesh.topology.dim - 1
    top_f, bot_f = sample.facet_tags.find(TOP), sample.facet_tags.find(BOTTOM)
    top = dolfinx.fem.Constant(mesh, PETSc.ScalarType(0.0))
    zero = PETSc.ScalarType(0.0)
    uy_bot = dolfinx.fem.locate_dofs_topological(V.sub(1), fdim, bot_f)
    uy_top = dolfinx.fem.locate_dofs_topological(V.sub(1), fdim, top_f)
    bcs = [dolfinx.fem.dirichletbc(zero, uy_bot, V.sub(1)),
           dolfinx.fem.dirichletbc(top, uy_top, V.sub(1))]
    if rough:
        ux = dolfinx.fem.locate_dofs_topological(V.sub(0), fdim,
                                                 np.concatenate([top_f, bot_f]))
    else:
        corner = dolfinx.mesh.locate_entities_boundary(
            mesh, 0, lambda x: np.isclose(x[0], 0.0) & np.isclose(x[1], 0.0))
        ux = dolfinx.fem.locate_dofs_topological(V.sub(0), 0, corner)
    bcs.append(dolfinx.fem.dirichletbc(zero, ux, V.sub(0)))
    return Platens(bcs, top, top_f, bot_f)


def lateral_pressure(sample: TaggedMesh, pressure: float
                     ) -> tuple[dolfinx.fem.Constant, list[tuple[ufl.core.expr.Expr, ufl.Measure]]]:
    """Constant normal pressure on the left and right faces.

    Returns (p, tractions): p a Constant [Pa] (change `p.value` to ramp it) and the list of
    (traction, measure) pairs that `PlasticityProblem(tractions=...)` takes.  The measures are
    those of `boundaries.pressure_on` (one load tagging per mesh), so more loads from
    `boundaries` may join them in one problem."""
    mesh = sample.mesh
    p = dolfinx.fem.Constant(mesh, PETSc.ScalarType(pressure))
    n = ufl.FacetNormal(mesh)
    sides = (sample.facet_tags.find(LEFT), sample.facet_tags.find(RIGHT))
    return p, [(-p * n, boundary_measure(mesh, facets)) for facets in sides]
