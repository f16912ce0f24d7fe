"""Creep under a held load: the rate law's steady state, reached through the plugin API.

The no-dilatancy model (β = 0, μ = μ̄(ε̇s)) under load control — lateral pressure σr and an axial
traction σa on the top face, both held — flows for ever once the stress ratio lies between μ̄l
and μ̄u.  In steady plane-strain flow the stresses stop changing, so the flow has no
out-of-plane part: s_zz = 0, σzz = (σxx + σyy)/2, hence η = q/|p| = √3 |σa − σr| / |σa + σr|,
and Eq 2.10 fixes the rate: μ̄(ε̇s) = η, ε̇s = ε̇s* (η − μ̄l)/(μ̄u − η); the platen moves at
ε̇yy = (√3/2) ε̇s (the flow ∝ s = (s, −s, 0))."""
import numpy as np
import pytest
import ufl
from petsc4py import PETSc

import dolfinx.fem

from fenics_granular.fem import (TOP, PlasticityProblem, displacement_space, lateral_pressure, platen_bcs,
                                 rectangle_sample)

from compression import SIGMA_A, SIGMA_R, sand

pytestmark = pytest.mark.dolfinx


def load_controlled(mat, h=20e-3):
    """(sample, problem, axial traction Constant [Pa], top uy dofs): the bottom on rollers with
    the corner (0, 0) pinned, the top face loaded by a traction, consolidated start."""
    sample = rectangle_sample(0.08, 0.14, h=h, algorithm="frontal-delaunay")
    mesh, V = sample.mesh, displacement_space(sample.mesh)
    bottom, _, pin = platen_bcs(V, sample).bcs                # the top's uy is left free
    bcs = [bottom, pin]
    sigma_a = dolfinx.fem.Constant(mesh, PETSc.ScalarType(SIGMA_A))
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=sample.facet_tags)
    _, sides = lateral_pressure(sample, -SIGMA_R)
    loads = [*sides, (ufl.as_vector((0.0, sigma_a)), ds(TOP))]
    problem = PlasticityProblem(V, mat, bcs, loads, initial_stress=[SIGMA_R, SIGMA_A, SIGMA_R, 0.0])
    top = dolfinx.fem.locate_dofs_topological(V.sub(1), 1, sample.facet_tags.find(TOP))
    return sample, problem, sigma_a, top


def test_held_load_creeps_at_the_rate_of_eq_2_10():
    """η = 1.3 (μ̄l = 1.15, μ̄u = 1.5, ε̇s* = 1 /s): ε̇s = 0.75 /s, ε̇yy = 0.6495 /s.  The load is
    raised at once and held for 0.5 s in steps of 5 ms; σzz relaxes towards p with a time
    constant of ≈ 20 ms.  The later steps of the hold start from the hold's own motion: in the
    steady state Newton has (almost) nothing left to do, where starting from the committed
    displacement took 5 iterations a step."""
    mat = sand("no-dilatancy")
    sample, problem, sigma_a, top = load_controlled(mat)
    eta = 1.3
    r = eta / np.sqrt(3.0)
    sigma_a.value = SIGMA_R * (1 + r) / (1 - r)                 # −736.9 kPa
    rate = mat.mu_bar_law.inverse(eta)
    dt, steps, uy = 5e-3, 100, []
    kinds, its = [], []
    for _ in range(steps):
        res = problem.solve(dt)
        assert res.converged, res.reason_name
        problem.commit()
        kinds.append(res.predictor)
        its.append(res.iterations)
        local = problem.u.x.array[top]
        uy.append(problem.comm.allreduce(local.sum()) / problem.comm.allreduce(local.size))
    assert rate == pytest.approx(0.75, rel=1e-12)
    assert kinds[:2] == ["tangent", "relax"] and set(kinds[2:]) == {"hold"}
    assert np.abs(problem.committed.rate - rate).max() <= 1e-8 * rate
    axial_rate = -(uy[-1] - uy[-2]) / dt / sample.height
    assert axial_rate == pytest.approx(np.sqrt(3.0) / 2.0 * rate, rel=1e-8)
    s = problem.committed.stress
    assert np.abs(s[:, 2] - 0.5 * (s[:, 0] + s[:, 1])).max() <= 1e-9 * abs(SIGMA_A)
    assert max(its[-20:]) <= 1 and its[1] >= 4
