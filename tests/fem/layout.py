"""The quadrature data layout the plugin relies on, checked on the mesh of this rank.

Run by test_quadrature.py in serial and, through parallel_checks.py, under mpirun -n 2."""
import numpy as np
import ufl

import dolfinx.fem
import dolfinx.fem.petsc
from petsc4py import PETSc

from fenics_granular.fem import QuadratureRule, compat, displacement_space


def check_layout(mesh, degree=2, ncomp=9):
    """Identity dofmap, owned cells then ghosts, points in basix order: raises AssertionError."""
    rule = QuadratureRule(mesh, degree)
    n_own, n_loc = compat.num_owned_cells(mesh), compat.num_local_cells(mesh)
    for nc in (1, ncomp):
        V = rule.space(nc)
        assert V.dofmap.index_map_bs == nc
        dofs = compat.cell_dofs(V)
        assert dofs.shape == (n_loc, rule.n_points)
        assert np.array_equal(dofs.ravel(), np.arange(n_loc * rule.n_points))
        assert V.dofmap.index_map.size_local == n_own * rule.n_points
        assert V.dofmap.index_map.num_ghosts == (n_loc - n_own) * rule.n_points

    # point order: Expression at the points == push-forward of basix points with the cell nodes
    x = mesh.geometry.x[:, :2][compat.geometry_dofs(mesh)[:n_own]]       # (cells, nodes, 2)
    X = rule.points
    if mesh.topology.cell_name() == "triangle":
        phi = np.stack([1 - X[:, 0] - X[:, 1], X[:, 0], X[:, 1]], axis=1)
    else:
        phi = np.stack([(1 - X[:, 0]) * (1 - X[:, 1]), X[:, 0] * (1 - X[:, 1]),
                        (1 - X[:, 0]) * X[:, 1], X[:, 0] * X[:, 1]], axis=1)
    expect = np.einsum("qn,cnd->cqd", phi, x).reshape(-1, 2)
    assert np.abs(rule.coordinates - expect).max() <= 1e-14

    # ffcx reads the values in the same layout: ∫ f·v dx with f written row-wise equals the
    # same integral of the UFL expression at the same rule, for every test dof (so also
    # within-cell point permutations and component interleaving would show)
    xs = ufl.SpatialCoordinate(mesh)
    g = ufl.as_vector([xs[0] ** 2 + 3 * xs[1], xs[0] * xs[1], ufl.sin(40 * xs[1])])
    f = rule.function(3)
    rule.write(f, rule.evaluate(g))
    # ghosts of f after the scatter equal a direct evaluation on the ghost cells
    ghosts = np.arange(n_own, n_loc, dtype=np.int32)
    if len(ghosts):
        direct = compat.eval_expression(rule.compile(g), mesh, ghosts).ravel()
        assert np.abs(f.x.array[rule.size * 3:] - direct).max() <= 1e-14
    W = displacement_space(mesh)
    v = ufl.TestFunction(W)

    def load(h):
        return dolfinx.fem.form((h[0] * v[0] + h[1] * v[1] + h[2] * (v[0] - 2 * v[1])) * rule.dx)

    b1 = dolfinx.fem.petsc.assemble_vector(load(f))
    b2 = dolfinx.fem.petsc.assemble_vector(load(g))
    for b in (b1, b2):
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    b1.axpy(-1.0, b2)
    assert b1.norm() <= 1e-13 * b2.norm()
    return rule
