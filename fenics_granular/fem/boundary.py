"""Boundary conditions of a compression sample: platens (displacement control) and lateral pressure.

Sign conventions: tension positive; the top displacement is negative in compression; a
confining pressure is positive (traction t = −p n on the lateral faces).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import ufl
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.mesh

from . import compat
from .boundaries import boundary_measure
from .mesh import BOTTOM, LEFT, RIGHT, TOP

if TYPE_CHECKING:
    from .mesh import Sample


@dataclass
class Platens:
    """The Dirichlet conditions of both platens; set `top.value` [m] (uy of the top, < 0 in
    compression) before each solve."""

    bcs: list
    top: dolfinx.fem.Constant
    top_facets: np.ndarray
    bottom_facets: np.ndarray


def platen_bcs(V: dolfinx.fem.FunctionSpace, sample: Sample, rough: bool = False) -> Platens:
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
    bcs = [dolfinx.fem.dirichletbc(zero, uy_bot, V.sub(1)), dolfinx.fem.dirichletbc(top, uy_top, V.sub(1))]
    if rough:
        ux = dolfinx.fem.locate_dofs_topological(V.sub(0), fdim, np.concatenate([top_f, bot_f]))
    else:
        corner = dolfinx.mesh.locate_entities_boundary(
            mesh, 0, lambda x: np.isclose(x[0], 0.0) & np.isclose(x[1], 0.0))
        ux = dolfinx.fem.locate_dofs_topological(V.sub(0), 0, corner)
    bcs.append(dolfinx.fem.dirichletbc(zero, ux, V.sub(0)))
    return Platens(bcs, top, top_f, bot_f)


def boundary_indicator(V: dolfinx.fem.FunctionSpace, facets: np.ndarray, component: int) -> dolfinx.fem.Function:
    """Function of V equal to 1 in `component` at every dof on `facets`, 0 elsewhere, on every
    rank (a dof can sit on a rank that does not hold the facet: summed over ranks first)."""
    w = dolfinx.fem.Function(V)
    dofs = dolfinx.fem.locate_dofs_topological(V.sub(component), V.mesh.topology.dim - 1, facets)
    w.x.array[dofs] = 1.0
    vec = compat.petsc_vec(w)
    vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    with vec.localForm() as loc:
        loc.array[:] = loc.array > 0
    vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
    return w


def lateral_pressure(sample: Sample, pressure: float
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
