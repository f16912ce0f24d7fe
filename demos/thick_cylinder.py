# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A law of your own: the collapse of a thick cylinder
#
# `fenics_granular` solves small-strain plasticity with *any* law that maps strains to
# stresses at the Gauss points.  This demo writes one — von Mises with linear hardening, in
# about forty lines of numpy — and loads a thick cylinder (inner radius Ri, outer radius Re,
# plane strain) by an internal pressure until it collapses.  The load loop grows its step while
# Newton finds it easy and cuts it where it does not, through `StepControl`; where no step
# converges any more, the cylinder has reached its collapse pressure.  We check it against the
# closed forms at the end:
#
# - first yield at the bore: p_e = σy (Re² − Ri²) / √(3 Re⁴ + (1 − 2ν)² Ri⁴);
# - collapse (perfectly plastic): p_lim = (2/√3) σy ln(Re/Ri).
#
# Run it from the repository's root with `PYTHONPATH=. python3 demos/thick_cylinder.py`, or
# under MPI: `PYTHONPATH=. mpirun -n 2 python3 demos/thick_cylinder.py` (`make demo` and the
# demo tests set the path; after `pip install .` no path is needed).  It takes a few seconds.

# %%
from functools import partial

import numpy as np
from mpi4py import MPI

from fenics_granular import (IsotropicElastic, Law, MisesLaw, PlasticityProblem, Response,
                             StepControl, SteppingError, boundary_facets, dirichlet_on,
                             displacement_space, force_on, from_gmsh, pressure_on)

comm = MPI.COMM_WORLD
say = partial(print, flush=True) if comm.rank == 0 else (lambda *args: None)   # rank 0 narrates


# %% [markdown]
# ## The law
# A `Law` evaluates many Gauss points in one call: `strain` holds one Mandel row
# [εxx, εyy, εzz, √2 εxy] per point (εzz = 0 in plane strain; tension positive), `state` the
# committed stress, strain and the history declared in `history` (here the equivalent plastic
# strain εp), and `dt` the step's length, which a rate-independent law ignores.  It returns a
# `Response`: stress, strain, the new history, the consistent tangent dσ/dε, and any extra
# per-point fields for output.  `IsotropicElastic` turns `E` and `nu` into K, G and the
# elastic matrix.  Yield: q = √(3/2)‖dev σ‖ ≤ σy + H εp; the return is radial, in closed form.

# %%
ONE = np.array([1.0, 1.0, 1.0, 0.0])           # the identity as a Mandel row
I_DEV = np.eye(4) - np.outer(ONE, ONE) / 3.0   # deviatoric projector


class Mises(IsotropicElastic, Law):
    """von Mises with linear isotropic hardening: E, sigma_y, H [Pa], nu [-]."""

    history = {"eps_p": 1}

    def __init__(self, E, nu, sigma_y, H=0.0):
        self.E, self.nu, self.sigma_y, self.H = E, nu, sigma_y, H

    def evaluate(self, strain, state, dt, guess=None):
        G, H = self.G, self.H
        C = self.elastic_tangent(4)
        trial = state.stress + (strain - state.strain) @ C          # elastic predictor
        s = trial - trial[:, :3].mean(axis=1)[:, None] * ONE         # its deviator
        norm_s = np.linalg.norm(s, axis=1)
        f = np.sqrt(1.5) * norm_s - (self.sigma_y + H * state.eps_p)
        d_eps_p = np.maximum(f, 0.0) / (3.0 * G + H)                 # plastic multiplier
        plastic = d_eps_p > 0.0
        a = np.zeros_like(norm_s)                                    # radial return: s -> (1 - a) s
        a[plastic] = 3.0 * G * d_eps_p[plastic] / (np.sqrt(1.5) * norm_s[plastic])
        stress = trial - a[:, None] * s
        n = s[plastic] / norm_s[plastic, None]                       # flow direction
        tangent = np.repeat(C[None], len(strain), axis=0)
        tangent[plastic] -= 2.0 * G * a[plastic, None, None] * I_DEV
        tangent[plastic] += ((2.0 * G * a[plastic] - 6.0 * G**2 / (3.0 * G + H))[:, None, None]
                             * n[:, :, None] * n[:, None, :])
        return Response(stress, strain.copy(), tangent, {"eps_p": state.eps_p + d_eps_p},
                        extra={"plastic": plastic.astype(float)})


E, nu, sigma_y = 200e9, 0.3, 250e6               # steel [Pa]; no hardening: a collapse load exists
law = Mises(E, nu, sigma_y, H=0.0)

# %% [markdown]
# The package ships the same law as `MisesLaw`; one call on random strains, with hardening,
# shows they agree (a law is plain numpy: test it at the points before the mesh).

# %%
strain = 1e-3 * np.random.default_rng(1).standard_normal((200, 4))
strain[:, 2] = 0.0                               # plane strain
mine, shipped = (m.evaluate(strain, m.initial_state(200, 4), dt=1.0)
                 for m in (Mises(E, nu, sigma_y, H=20e9), MisesLaw(E, nu, sigma_y, H=20e9)))
assert np.allclose(mine.stress, shipped.stress, rtol=1e-12, atol=1e-3)
assert np.allclose(mine.tangent, shipped.tangent, rtol=1e-12, atol=1e-3)
say(f"own law = MisesLaw at {len(strain)} points, {int(mine.extra['plastic'].sum())} of them "
    "plastic")

# %% [markdown]
# ## The mesh: a quarter annulus from gmsh
# `from_gmsh(build)` runs `build()` on rank 0 — any gmsh geometry and mesher you like, here
# gmsh's OpenCASCADE kernel — and distributes the mesh over all ranks.  By symmetry a quarter
# suffices.  `build` must leave a meshed model with a physical group of cells; the boundary
# parts are found below by coordinates, so it needs no facet groups.

# %%
Ri, Re, h = 0.1, 0.2, 0.02                       # [m]


def build():
    """A quarter of the ring Ri <= r <= Re, x, y >= 0: two discs cut, then cut to a square."""
    import gmsh

    occ = gmsh.model.occ
    ring, _ = occ.cut([(2, occ.addDisk(0, 0, 0, Re, Re))], [(2, occ.addDisk(0, 0, 0, Ri, Ri))])
    quarter, _ = occ.intersect(ring, [(2, occ.addRectangle(0, 0, 0, Re, Re))])
    occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [tag for _, tag in quarter], 1)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.Algorithm", 5)               # Delaunay
    gmsh.model.mesh.generate(2)


mesh, _, _ = from_gmsh(build)
V = displacement_space(mesh)                     # P2 (P1 triangles lock under isochoric flow)
say(f"{comm.size} rank(s), {V.dofmap.index_map.size_global * 2} dofs")

# %% [markdown]
# ## Boundary conditions and the load
# `boundary_facets(mesh, marker)` finds the part of the boundary where `marker(x)` holds
# (compare coordinates with `np.isclose`: the nodes of a gmsh mesh are exact to ~1e-12 m only).
# The symmetry planes are rollers, one displacement component held by `dirichlet_on`; the bore
# carries the pressure of `pressure_on`, whose `Constant` we change at every step.

# %%
bore = boundary_facets(mesh, lambda x: np.isclose(np.hypot(x[0], x[1]), Ri))
x_plane = boundary_facets(mesh, lambda x: np.isclose(x[0], 0.0))
y_plane = boundary_facets(mesh, lambda x: np.isclose(x[1], 0.0))
bcs = [dirichlet_on(V, x_plane, component=0)[0], dirichlet_on(V, y_plane, component=1)[0]]
p, load = pressure_on(mesh, bore, 0.0)
problem = PlasticityProblem(V, law, bcs, [load])

# %% [markdown]
# ## The load loop
# The load parameter t runs from 0 to 1, p = t·p_max, with p_max beyond the collapse load.
# `StepControl` holds the step size: `next_dt` proposes it (never past the end), `failed`
# halves it after a diverged step — and raises `SteppingError` once it would fall below
# dt_nominal/2^max_cuts —, `succeeded` lets it grow by `grow` after an easy step.  Under
# pressure control the cylinder has no equilibrium beyond the collapse load, so there the
# steps fail at every size: the last converged pressure is the collapse pressure of the mesh.
#
# There is no time in this problem: the law ignores dt, so any dt > 0 gives the same answer,
# and we pass dt = 1 per step.  (For a rate-dependent law, dt is the material's time: choose
# it as the step's strain increment over the loading rate you mean.)

# %%
p_lim = 2.0 / np.sqrt(3.0) * sigma_y * np.log(Re / Ri)
p_e = sigma_y * (Re**2 - Ri**2) / np.sqrt(3.0 * Re**4 + (1.0 - 2.0 * nu) ** 2 * Ri**4)
p_max = 1.2 * p_lim
r_gauss = np.hypot(*problem.rule.coordinates[:, :2].T)       # radius of this rank's Gauss points


def q_lame(p, r):
    """Lamé's elastic q at radius r under the bore pressure p (plane strain, σzz = ν(σrr + σθθ))."""
    return p * Ri**2 / (Re**2 - Ri**2) * np.sqrt(3.0 * Re**4 / r**4 + (1.0 - 2.0 * nu) ** 2)


control = StepControl(dt_nominal=0.1, dt=0.025, max_cuts=7, grow=2.0, easy_iterations=4)
t, history, cuts = 0.0, [], 0
while t < 1.0:
    dt = control.next_dt(t, 1.0)
    p.value = (t + dt) * p_max
    result = problem.solve(dt=1.0)
    if not result.converged:
        problem.reject()                          # back to the committed step
        cuts += 1
        try:
            control.failed(t, result.reason_name)
        except SteppingError:
            break                                 # no step converges any more: collapse
        continue
    problem.commit()
    control.succeeded(result.iterations)
    t += dt
    fields = problem.point_fields()              # this rank's Gauss points: reduce over ranks
    plastic = comm.allreduce(fields["plastic"].sum())
    misfit = comm.allreduce(np.abs(fields["q"] - q_lame(t * p_max, r_gauss)).max(), op=MPI.MAX)
    history.append((t * p_max, plastic, force_on(problem, x_plane, 0), misfit / sigma_y))
    say(f"p = {t * p_max / 1e6:7.2f} MPa ({t * p_max / p_lim:6.1%} of p_lim)"
        f"  newton {result.iterations}  plastic points {int(plastic):5d}"
        f"  next step {control.dt * p_max / 1e6:6.2f} MPa")

# %% [markdown]
# ## Against the closed forms
# The pressure where the first Gauss point yields brackets p_e (the Gauss points nearest the bore
# sit a little outside it, so they yield a little later), and the last converged pressure is the
# collapse load of this mesh, within a percent of p_lim.  `force_on` gives the force with which
# the other half of the cylinder pushes on the plane x = 0 (into the body positive): it pulls,
# and by equilibrium it balances the pressure on the bore, −p·Ri per unit thickness.

# %%
pressures = np.array([row[0] for row in history])
first = int(np.argmax([row[1] > 0 for row in history]))
p_last, misfit = pressures[-1], history[first - 1][3]
p_before, p_after = pressures[first - 1] / 1e6, pressures[first] / 1e6
say(f"elastic: q at the Gauss points against Lame's, max difference {misfit:.1e} sigma_y at "
    f"p = {p_before:.2f} MPa")
say(f"first yield between {p_before:.2f} and {p_after:.2f} MPa; "
    f"closed form p_e = {p_e / 1e6:.2f} MPa")
say(f"collapse: last converged p = {p_last / 1e6:.2f} MPa after {len(history)} steps and "
    f"{cuts} cut-backs; closed form p_lim = {p_lim / 1e6:.2f} MPa ({p_last / p_lim - 1:+.2%})")
say(f"force on the plane x = 0: {history[-1][2] / 1e6:.4f} MN/m, "
    f"-p Ri = {-p_last * Ri / 1e6:.4f} MN/m")
assert misfit < 0.02 and p_before <= p_e / 1e6 < p_after
assert abs(p_last / p_lim - 1.0) < 0.01, p_last / p_lim
assert abs(history[-1][2] / (-p_last * Ri) - 1.0) < 1e-8
