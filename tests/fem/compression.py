"""Shared set-up of the fem tests: plane-strain compression of the 80 × 140 mm sample.

Consolidated state σxx = σzz = −105 kPa, σyy = −210 kPa (paper §4.2), constant lateral pressure,
smooth platens, the top moved at a constant axial strain rate; pseudo-time, unit total time.
"""
import numpy as np

from fenics_granular.fem.boundary import compression_problem
from fenics_granular.material import Eq29Dilatancy, Material

SIGMA_R, SIGMA_A = -105e3, -210e3


def sand(model="rate-dependent"):
    """§4.2 elasticity and friction, Eq 2.9 dilatancy with β* = tan 15°, εs* = 0.02."""
    return Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                    dilatancy=Eq29Dilatancy(np.tan(np.radians(15.0)), 0.02), model=model)


def build(mat, h=20e-3, weak=None, quads=False, rough=False, **kw):
    """(sample, problem, platens); weak = factor on mu_l/mu_u in a disc of radius 12 mm at
    mid-height of the left side (None: homogeneous)."""
    return compression_problem(mat, h=h, quads=quads, sigma_lateral=SIGMA_R, sigma_axial0=SIGMA_A,
                               weak=None if weak is None else (weak, 0.012), rough=rough, **kw)


def run(sample, problem, platens, axial_strain, n_steps, on_step=None):
    """Load in n_steps equal steps to `axial_strain` (> 0 compression) over unit time."""
    dt = 1.0 / n_steps
    history = []
    for k in range(1, n_steps + 1):
        platens.top.value = -axial_strain * k / n_steps * sample.height
        res = problem.solve(dt)
        assert res.converged, (k, res.reason_name, res.return_map_failures, res.residual_norms)
        problem.commit()
        history.append(res)
        if on_step is not None:
            on_step(k, res)
    return history
