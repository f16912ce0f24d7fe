# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # Following a snap-back with `IndirectControl`
#
# When a shear band softens faster than the rest of the sample can unload elastically, the
# load–displacement path turns back: past that point there is no equilibrium for a deeper
# platen, and Newton fails at every step size.  A servo-controlled test keeps going by
# controlling something that still grows — here the lateral expansion of the sample — and
# lets the platen displacement follow.  `fenics_granular.fem.control.IndirectControl` does the
# same: the platen's Dirichlet value λ becomes an unknown, fixed by one linear constraint
# l·u = c, and each Newton iteration is a bordered solve (two back-substitutions, one
# factorisation).
#
# `PYTHONPATH=. python3 demos/snap_back.py` or `PYTHONPATH=. mpirun -n 2 python3 demos/snap_back.py`
# from the repository's root (≈ 20 s; no path needed after `pip install .`).

# %%
from dataclasses import replace
from pathlib import Path

import numpy as np
import ufl
from mpi4py import MPI

from fenics_granular import (IndirectControl, Material, PeakDilatancy, PlasticityProblem,
                             boundary_measure, cells_in_disc, displacement_space, force_on,
                             lateral_pressure, msh_sample, platen_bcs)

comm = MPI.COMM_WORLD


def say(*args):
    if comm.rank == 0:
        print(*args, flush=True)


# %% [markdown]
# ## A sample that snaps back
# Dense sand without the rate term (μ̄ = μ̄l, classic plasticity), dilatancy from Eq 2.9, and
# a weaker disc at mid-height of the left side where the band nucleates.  A vanishing
# viscosity, μ̄ = μ̄l + η ε̇s (Eq 2.10 with ε̇s* = R large and μ̄u − μ̄l = ηR, linear at every rate
# met), turns the jump of the equilibrium path where the band forms into a fast but continuous
# event; the snap-back itself is a property of the static path and stays.

# %%
eta, R = 0.0025, 1e6
sand = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.15 + eta * R, rate_star=R,
                dilatancy=PeakDilatancy(np.tan(np.radians(15.0)), 0.02))
# the committed 8 mm mesh (meshes/rect80x140_h8_delaunay.msh): another gmsh would triangulate
# differently, and where a coarse sample's band turns back depends on its triangles
MESH = Path(__file__).resolve().parents[1] / "meshes" / "rect80x140_h8_delaunay.msh"
sample = msh_sample(MESH)
V = displacement_space(sample.mesh)
platens = platen_bcs(V, sample)
_, tractions = lateral_pressure(sample, 105e3)
weak = replace(sand, mu_l=1.05, mu_u=1.05 + eta * R)
zones = [(cells_in_disc(sample.mesh, (0.0, 0.07), 0.012), weak)]
problem = PlasticityProblem(V, sand, platens.bcs, tractions, zones=zones,
                            initial_stress=[-105e3, -210e3, -105e3, 0.0])

# %% [markdown]
# ## The control: mean lateral expansion
# l·u = mean of u_x on the right face minus the mean on the left face (a linear functional
# of the test function).  The control is told about every committed step, also those taken
# under displacement control, so its predictor knows the last increments when it takes over.

# %%
v = ufl.TestFunction(V)
ds_left, ds_right = (boundary_measure(sample.mesh, sample.facets(s)) for s in ("left", "right"))
H, W = sample.height, sample.width
control = IndirectControl(problem, platens.top, v[0] / H * ds_right - v[0] / H * ds_left)


def measure():
    """(axial strain, σ1/σ3) of the committed step: the platen's force into the sample over
    the width is σ1 (compression positive), the lateral pressure σ3."""
    sigma_1 = force_on(problem, platens.top_facets, 1) / W
    return -float(platens.top.value) / H, sigma_1 / 105e3


# %% [markdown]
# ## Displacement control until Newton gives up
# Steps of 0.1 % axial strain over unit pseudo-time (dt = strain increment / 0.085 per unit);
# a failed step is halved; two halvings in a row mark the turning point.

# %%
d_eps, eps, path, fails = 1e-3, 0.0, [], 0
while fails < 2 and eps < 0.06:
    platens.top.value = -(eps + d_eps) * H
    result = problem.solve(dt=d_eps / 0.085)
    if not result.converged:
        problem.reject()
        control.reject()
        d_eps, fails = 0.5 * d_eps, fails + 1
        continue
    problem.commit()
    control.commit()
    eps, fails = eps + d_eps, 0
    path.append(("axial", *measure()))
say(f"displacement control: {len(path)} steps to eps_a = {100 * eps:.3f} %, "
    f"peak sigma1/sigma3 {max(p[2] for p in path):.3f}; then no step converges")

# %% [markdown]
# ## Lateral control past the turning point
# The expansion grows by an increment per step, started at a quarter of the last converged
# step's and halved after a failure; the platen position is solved for.
# We follow the path until the platen is deeper than where axial control gave up: in between,
# the axial strain first runs *back* while the stress ratio drops — the snap-back.

# %%
previous = problem.committed_displacement - problem.last_increment
dc = 0.25 * (control.value() - control.value(previous))
lateral = []
while len(lateral) < 80 and (not lateral or lateral[-1][1] <= eps + 2 * d_eps):
    control.target = control.value(problem.committed_displacement) + dc
    result = problem.solve(dt=d_eps / 0.085, control=control)
    if not result.converged:
        problem.reject()
        control.reject()
        dc *= 0.5
        continue
    problem.commit()
    control.commit()
    # the constraint is linear: the bordered Newton meets the prescribed expansion exactly
    assert abs(control.value() - control.target) <= 1e-9 * abs(control.target), "target missed"
    lateral.append(("lateral", *measure()))
low = min(p[1] for p in lateral)
say(f"lateral control: {len(lateral)} steps; eps_a ran back from {100 * eps:.3f} % to "
    f"{100 * low:.3f} % while sigma1/sigma3 fell to {lateral[-1][2]:.3f}; Newton "
    f"{result.iterations} its in the last step")
assert low < eps - 1e-5, "no snap-back followed"
# a snap-back softens: the stress ratio ends below the peak of the displacement-controlled path
assert lateral[-1][2] < max(p[2] for p in path), "the stress ratio did not fall"
