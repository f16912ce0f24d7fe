"""A user's own nonlocal law, and a column to run it in.

`SofteningMises`: von Mises with a piecewise-linear strength S(εp), hardening H1 up to
εp = ε1 and H2 beyond, plus the gradient friction of `material.gradient` written for q:
yield q = S(εp) + g (εp − ε̄), associative radial return in closed form on one linear branch
of S (or the next one if the step crosses ε1), so every coupling block has a closed form
(H the slope of the branch the step ends on):

    dΔεp/dε = √6 G n̂ / (3G + H + g),     dΔεp/dε̄ = g / (3G + H + g),
    dσ/dε̄ = −√6 G n̂ dΔεp/dε̄.

It shows that `fem.PlasticityProblem` couples any law that declares `nonlocal_variable` and
returns `coupling`.  Column: x ∈ [0, W], y ∈ [0, L], rollers on the sides (ux = 0), bottom
uy = 0, top uy given: a uniaxial-strain column whose fields depend on y alone.  (Its 1D
softening zone has the closed-form width of `material.gradient.width_from_slope`; under
displacement control Newton follows the uniform softening branch, so test_gradient_width.py
controls the zone's opening instead: docs/notes/physics.md.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.mesh

from fenics_granular.fem import PlasticityProblem, displacement_space
from fenics_granular.material.law import IsotropicElastic, Law, Response
from fenics_granular.material.tensors import SQRT32, dev_projector, elastic_trial, identity

SQRT6 = np.sqrt(6.0)


@dataclass(frozen=True)
class SofteningMises(IsotropicElastic, Law):
    """E, nu, sigma_y [Pa]; H1 [Pa] (hardening up to eps1), H2 [Pa] (softening beyond);
    g [Pa] (gradient modulus); length [m] (internal length)."""

    E: float
    nu: float
    sigma_y: float
    H1: float
    eps1: float
    H2: float
    g: float
    length: float

    history = {"eps_p": 1}
    nonlocal_variable = "eps_p"

    def strength(self, eps_p):
        """S(εp) [Pa] and its slope."""
        over = eps_p > self.eps1
        s = (self.sigma_y + self.H1 * np.minimum(eps_p, self.eps1)
             + self.H2 * np.maximum(eps_p - self.eps1, 0))
        return s, np.where(over, self.H2, self.H1)

    def _return(self, q_tr, eps_n, ebar):
        """Δεp and the slope H of the branch it ends on."""
        G, g = self.G, self.g
        f = q_tr - self.strength(eps_n)[0] - g * (eps_n - ebar)
        H = self.strength(eps_n)[1]
        dl = np.maximum(f, 0.0) / (3.0 * G + H + g)
        cross = (eps_n <= self.eps1) & (eps_n + dl > self.eps1)   # onto the softening branch
        f2 = (q_tr - self.sigma_y - self.H1 * self.eps1 - self.H2 * (eps_n - self.eps1)
              - g * (eps_n - ebar))
        dl = np.where(cross, f2 / (3.0 * G + self.H2 + g), dl)
        return dl, np.where(cross, self.H2, H)

    def evaluate(self, strain, state, dt, guess=None, nonlocal_value=None):
        K, G, g = self.K, self.G, self.g
        nc = strain.shape[1]
        one = identity(nc)
        ebar = state.eps_p if nonlocal_value is None else nonlocal_value
        s_tr, p, s_norm = elastic_trial(state.stress, strain - state.strain, K, G)
        dl, H = self._return(SQRT32 * s_norm, state.eps_p, ebar)
        den = 3.0 * G + H + g
        pl = dl > 0
        a = np.divide(3.0 * G * dl, SQRT32 * s_norm, out=np.zeros_like(s_norm), where=pl)
        nhat = np.divide(s_tr, s_norm[:, None], out=np.zeros_like(s_tr), where=s_norm[:, None] > 0)
        tangent = np.broadcast_to(self.elastic_tangent(nc), (len(dl), nc, nc)).copy()
        nn = nhat[pl, :, None] * nhat[pl, None, :]
        tangent[pl] -= 2.0 * G * a[pl, None, None] * dev_projector(nc)
        tangent[pl] += (2.0 * G * a[pl] - 6.0 * G * G / den[pl])[:, None, None] * nn
        d_source = np.where(pl, g / den, 0.0)
        d_strain = np.where(pl[:, None], SQRT6 * G * nhat / den[:, None], 0.0)
        coupling = {"source": state.eps_p + dl, "d_source_d_strain": d_strain,
                    "d_stress_d_nonlocal": -SQRT6 * G * nhat * d_source[:, None],
                    "d_source_d_nonlocal": d_source}
        return Response(s_tr * (1.0 - a)[:, None] + p[:, None] * one, strain.copy(), tangent,
                        {"eps_p": state.eps_p + dl}, coupling=coupling,
                        extra={"plastic": pl.astype(float)})


def column(law, n_rows, weak_law, height=1.0, width=0.02, comm=MPI.COMM_WORLD, stress0=None,
           options=None, weak_half_height=None):
    """(problem, top Constant) of the uniaxial-strain column (module docstring), `n_rows` cells
    high and one wide (crossed triangles), `weak_law` in the middle row (the imperfection), or
    in the cells within `weak_half_height` [m] of mid-height (the same zone on every mesh)."""
    mesh = dolfinx.mesh.create_rectangle(comm, [np.zeros(2), np.array([width, height])],
                                         [1, n_rows], dolfinx.mesh.CellType.triangle,
                                         diagonal=dolfinx.mesh.DiagonalType.crossed)
    V = displacement_space(mesh)
    fdim = 1

    def dofs(component, marker):
        facets = dolfinx.mesh.locate_entities_boundary(mesh, fdim, marker)
        return dolfinx.fem.locate_dofs_topological(V.sub(component), fdim, facets)

    zero = PETSc.ScalarType(0.0)
    top = dolfinx.fem.Constant(mesh, zero)
    sides = dofs(0, lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], width))
    bcs = [dolfinx.fem.dirichletbc(zero, sides, V.sub(0)),
           dolfinx.fem.dirichletbc(zero, dofs(1, lambda x: np.isclose(x[1], 0.0)), V.sub(1)),
           dolfinx.fem.dirichletbc(top, dofs(1, lambda x: np.isclose(x[1], height)), V.sub(1))]
    cells = np.arange(mesh.topology.index_map(2).size_local, dtype=np.int32)
    y = dolfinx.mesh.compute_midpoints(mesh, 2, cells)[:, 1]
    half = height / n_rows / 2 if weak_half_height is None else weak_half_height
    mid = cells[np.abs(y - height / 2) < half]
    return PlasticityProblem(V, law, bcs, zones=[(mid, weak_law)], initial_stress=stress0,
                             petsc_options=options, nonlocal_degree=2), top
