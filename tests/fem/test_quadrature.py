"""Quadrature data layout (serial here, parallel in test_parallel.py), cell averages, weights."""
import numpy as np
import pytest
import ufl

from fenics_granular.fem import QuadratureRule, default_degree, rectangle_sample

from layout import check_layout

pytestmark = pytest.mark.dolfinx


@pytest.mark.parametrize("quads", [False, True])
def test_layout_serial(quads):
    sample = rectangle_sample(0.08, 0.14, h=20e-3, quads=quads, algorithm="frontal-delaunay")
    rule = check_layout(sample.mesh, default_degree(sample.mesh, 2))
    assert rule.n_points == (9 if quads else 3)


def test_cell_average_and_volumes():
    """Σ volumes = area; the cell average of a linear field is its value at the centroid."""
    sample = rectangle_sample(0.08, 0.14, h=20e-3, algorithm="frontal-delaunay")
    mesh = sample.mesh
    rule = QuadratureRule(mesh, 2)
    assert abs(rule.integrate(np.ones(rule.size)) - 0.08 * 0.14) <= 1e-15
    x = ufl.SpatialCoordinate(mesh)
    lin = rule.evaluate(2 * x[0] - 5 * x[1])[:, 0]
    mid = rule.coordinates.reshape(rule.n_cells, rule.n_points, 2).mean(axis=1)
    assert np.allclose(rule.cell_average(lin), 2 * mid[:, 0] - 5 * mid[:, 1], rtol=0, atol=1e-15)
    # vector rows average component-wise
    both = np.stack([lin, 3 * lin], axis=1)
    assert np.allclose(rule.cell_average(both)[:, 1], 3 * rule.cell_average(lin), atol=1e-15)
