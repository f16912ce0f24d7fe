"""Quadrature-point data: spaces, evaluation of UFL expressions at the Gauss points, cell averages.

Layout (asserted in tests/fem/test_quadrature.py, serial and parallel): the quadrature dofmap is
the identity, dof = local_cell · n_points + point, owned cells first, then ghost cells; a
vector quadrature function of `ncomp` components stores point-major blocks of `ncomp`.  So the
owned Gauss points are rows 0 … n_owned_points − 1 of every (N, ncomp) array here, in the order
of `basix.make_quadrature(cell, degree)`, and `point_cells[i]` is the local cell of row i.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import ufl

import basix
import dolfinx.fem

from . import compat

if TYPE_CHECKING:
    import numpy.typing as npt

    import dolfinx.mesh


def default_degree(mesh: dolfinx.mesh.Mesh, k: int) -> int:
    """Quadrature degree that integrates the stiffness of P_k exactly for constant C:
    2(k − 1) on triangles (3 points for P2), 2k on quadrilaterals (Q_k strain is degree k per
    direction; 3×3 Gauss for Q2, 2×2 for Q1)."""
    if mesh.topology.cell_name() == "triangle":
        return max(2 * (k - 1), 1)
    return 2 * k


class QuadratureRule:
    """The Gauss points of the owned cells of `mesh` at `degree` (the ffcx "default" rule).

    points (n_points, tdim) reference coordinates and weights (n_points,); point_cells (N,);
    volumes (N,): w_q·abs(det J) [m²/m of thickness], so Σ volumes f = ∫ f dx."""

    def __init__(self, mesh: dolfinx.mesh.Mesh, degree: int) -> None:
        self.mesh = mesh
        self.degree = degree
        self.points, self.weights = basix.make_quadrature(compat.basix_cell(mesh), degree)
        self.n_points = len(self.weights)
        self.n_cells = compat.num_owned_cells(mesh)
        self.cells = np.arange(self.n_cells, dtype=np.int32)
        self.size = self.n_cells * self.n_points
        self.point_cells = np.repeat(self.cells, self.n_points)
        self.dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": degree,
                                                           "quadrature_scheme": "default"})
        detj = self.evaluate(abs(ufl.JacobianDeterminant(mesh)))[:, 0]
        self.volumes = detj * np.tile(self.weights, self.n_cells)
        self._coords = None

    def space(self, ncomp: int = 1) -> dolfinx.fem.FunctionSpace:
        """The quadrature space of `ncomp` components per point on this rule."""
        return compat.quadrature_space(self.mesh, self.degree, ncomp)

    def function(self, ncomp: int = 1, name: str | None = None) -> dolfinx.fem.Function:
        """A new Function on `space(ncomp)`."""
        f = dolfinx.fem.Function(self.space(ncomp), name=name)
        return f

    def compile(self, expr: ufl.core.expr.Expr) -> dolfinx.fem.Expression:
        """A dolfinx Expression of `expr` at the points (compile once, evaluate every iteration)."""
        return dolfinx.fem.Expression(expr, self.points)

    def evaluate(self, expr: ufl.core.expr.Expr | dolfinx.fem.Expression) -> np.ndarray:
        """Rows (N, ncomp) of a UFL expression (or compiled Expression) at the owned points."""
        if not isinstance(expr, dolfinx.fem.Expression):
            expr = self.compile(expr)
        values = compat.eval_expression(expr, self.mesh, self.cells)
        return values.reshape(self.size, -1)

    @property
    def coordinates(self) -> np.ndarray:
        """Physical coordinates (N, gdim) [m] of the owned Gauss points."""
        if self._coords is None:
            self._coords = self.evaluate(ufl.SpatialCoordinate(self.mesh))
        return self._coords

    def write(self, f: dolfinx.fem.Function, rows: npt.ArrayLike) -> None:
        """Store rows (N, ncomp) at the owned points of quadrature function `f`, update ghosts."""
        bs = f.function_space.dofmap.index_map_bs
        f.x.array[: self.size * bs] = np.asarray(rows).reshape(-1)
        f.x.scatter_forward()

    def cell_average(self, rows: npt.ArrayLike) -> np.ndarray:
        """Exact cell averages (n_cells, …) of point values rows (N, …): the L2 projection onto
        DG0 with a quadrature-consistent mass, Σ_q w_q|J| f_q / Σ_q w_q|J|."""
        rows = np.asarray(rows, dtype=float)
        w = self.volumes.reshape(self.n_cells, self.n_points)
        r = rows.reshape((self.n_cells, self.n_points) + rows.shape[1:])
        wr = w.reshape(w.shape + (1,) * (rows.ndim - 1))
        return (wr * r).sum(axis=1) / wr.sum(axis=1)

    def integrate(self, values: npt.ArrayLike) -> float:
        """∫ f dx over the whole (distributed) mesh from point values (N,), summed over ranks."""
        local = float(np.dot(self.volumes, values))
        return self.mesh.comm.allreduce(local)
