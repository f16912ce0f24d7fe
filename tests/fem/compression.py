"""Shared set-up of the fem tests: plane-strain compression of the 80 × 140 mm sample.

Consolidated state σxx = σzz = −105 kPa, σyy = −210 kPa (paper §4.2), constant lateral pressure,
smooth platens, the top moved at a constant axial strain rate; pseudo-time, unit total time.
"""
from dataclasses import replace

import numpy as np
from petsc4py import PETSc

import dolfinx.fem

from fenics_granular.fem import (PlasticityProblem, cells_in_disc, displacement_space,
                                 lateral_pressure, platen_bcs, rectangle_sample)
from fenics_granular.material import PeakDilatancy, Material

SIGMA_R, SIGMA_A = -105e3, -210e3     # Pa, lateral (held) and initial axial stress
WEAK_RADIUS = 0.012                   # m, the weak disc at mid-height of the left side


def sand(model="rate-dependent"):
    """§4.2 elasticity and friction, Eq 2.9 dilatancy with β* = tan 15°, εs* = 0.02."""
    return Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                    dilatancy=PeakDilatancy(np.tan(np.radians(15.0)), 0.02), model=model)


def build(mat, h=20e-3, weak=None, quads=False, rough=False, degree=2, offset=0.0, law_of=None,
          **kw):
    """(sample, problem, platens) of the 80 × 140 mm sample with element size `h` [m]: smooth (or
    `rough`) platens, SIGMA_R as a pressure on the sides, the consolidated initial stress
    [σr, σa, σr, 0]; weak = factor on mu_l/mu_u in a disc of radius 12 mm at mid-height of the
    left side (None: homogeneous); offset [m]: both platens' uy set to it before the problem is
    made (a rigid lift of the sample, the bottom held there: a second non-zero Dirichlet value).
    law_of: a function Material -> Law applied to both materials (e.g. a `GradientLaw`).
    Other keywords go to `PlasticityProblem`."""
    sample = rectangle_sample(0.08, 0.14, h=h, quads=quads, algorithm="frontal-delaunay")
    V = displacement_space(sample.mesh, degree)
    platens = platen_bcs(V, sample, rough=rough)
    if offset:
        bottom = dolfinx.fem.locate_dofs_topological(V.sub(1), 1, platens.bottom_facets)
        platens.bcs[0] = dolfinx.fem.dirichletbc(PETSc.ScalarType(offset), bottom, V.sub(1))
        platens.top.value = offset
    _, tractions = lateral_pressure(sample, -SIGMA_R)
    zones, law_of = [], law_of or (lambda m: m)
    if weak is not None:
        cells = cells_in_disc(sample.mesh, (0.0, sample.height / 2), WEAK_RADIUS)
        zones = [(cells, law_of(replace(mat, mu_l=weak * mat.mu_l, mu_u=weak * mat.mu_u)))]
    problem = PlasticityProblem(V, law_of(mat), platens.bcs, tractions, zones=zones,
                                initial_stress=[SIGMA_R, SIGMA_A, SIGMA_R, 0.0], **kw)
    return sample, problem, platens


def run(sample, problem, platens, axial_strain, n_steps, on_step=None, offset=0.0):
    """Load in n_steps equal steps to `axial_strain` (> 0 compression) over unit time (the top
    from `offset`, build's)."""
    dt = 1.0 / n_steps
    history = []
    for k in range(1, n_steps + 1):
        platens.top.value = offset - axial_strain * k / n_steps * sample.height
        res = problem.solve(dt)
        assert res.converged, (k, res.reason_name, res.return_map_failures, res.residual_norms)
        problem.commit()
        history.append(res)
        if on_step is not None:
            on_step(k, res)
    return history


def shuffled(saved, seed=0):
    """Checkpoint rows in another order, group by group (as another partition writes them)."""
    from fenics_granular.fem.restart_rows import row_groups

    rng, out = np.random.default_rng(seed), dict(saved)
    for rows, keys in row_groups(saved).items():
        perm = rng.permutation(len(saved[rows]))
        for k in (rows, *keys):
            out[k] = saved[k][perm]
    return out
