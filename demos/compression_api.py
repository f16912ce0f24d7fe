# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A compression test built on the plugin API
#
# This demo builds a plane-strain compression test from the pieces of `fenics_granular.fem`,
# step by step: mesh → displacement space → boundary conditions → `PlasticityProblem` →
# a load loop with commit/reject → the platen reaction → XDMF output for ParaView.
# Nothing here is scene code: it is what you write for your own problem.
#
# Run it from the repository's root with `PYTHONPATH=. python3 demos/compression_api.py` or
# `PYTHONPATH=. mpirun -n 2 python3 demos/compression_api.py` (no path needed after
# `pip install .`); it writes `demo-output/compression_api/`.  The sample stays homogeneous
# (no imperfection), so at the end we check every Gauss point against the material-point
# driver — the same law integrated at one point under the same stress path.

# %%
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_granular import (FieldWriter, PlasticityProblem, StepControl, displacement_space,
                             driver, force_on, lateral_pressure, platen_bcs, rectangle_sample,
                             triaxial_calibration)

comm = MPI.COMM_WORLD
out = Path("demo-output/compression_api")


def say(*args):
    if comm.rank == 0:
        print(*args, flush=True)


# %% [markdown]
# ## The mesh
# An 80 × 140 mm rectangle of triangles, made by gmsh (its Delaunay mesher) on rank 0 and
# distributed over all ranks.  Lengths are metres inside the plugin.  Facet tags name the four
# sides (`sample.facets("top")`); any other geometry: `from_gmsh` (see `thick_cylinder.py`).

# %%
sample = rectangle_sample(width=0.08, height=0.14, h=10e-3)

# %% [markdown]
# ## The space and the law
# Vector P2 displacements (P1 triangles lock under isochoric plastic flow).  The law is the
# paper's §3 calibration of the granular cone: `triaxial_calibration()` returns a `Material`,
# whose `.law` is its model variant — any `material.law.Law` would do here.

# %%
V = displacement_space(sample.mesh)
# μ̄l = 0.9, μ̄u = 1.6, ε̇s* = 0.0085 /s, β* = 0.2, εs* = 0.05
material = triaxial_calibration()
say(f"{comm.size} rank(s), {V.dofmap.index_map.size_global * 2} dofs; law: "
    f"{type(material.law).__name__}")

# %% [markdown]
# ## Boundary conditions and loads
# Smooth platens: the bottom holds uy = 0, the top prescribes uy through a `Constant`, one
# corner is pinned in x.  A constant lateral pressure of 105 kPa acts on both sides.  The
# sample starts from the consolidated stress σxx = σzz = −105 kPa, σyy = −210 kPa (Mandel row
# [xx, yy, zz, √2 xy], tension positive), in equilibrium with those loads.

# %%
platens = platen_bcs(V, sample)
_, tractions = lateral_pressure(sample, 105e3)
s0 = [-105e3, -210e3, -105e3, 0.0]
problem = PlasticityProblem(V, material, platens.bcs, tractions, initial_stress=s0)

# %% [markdown]
# ## The load loop
# Each step sets the new boundary data, solves, and commits only a converged step; a failed
# one is rejected (displacement and state go back to the committed step) and retried with a
# smaller increment.  `StepControl` keeps the step size: `failed` halves it (and raises
# `SteppingError` below nominal/2^max_cuts), `succeeded` grows it back after an easy step.
# dt is the *material's* time step — it sets the plastic rates of the rate-dependent law (here
# 10⁻³ /s axial) — while the initial guess of Newton follows the change of the boundary data
# (`StepResult.predictor`).  `force_on` is the force with which the platen pushes into the
# sample (> 0 in compression), so the axial stress, tension positive, is −force/width.

# %%
rate, n_steps, eps_end = 1e-3, 20, 0.05      # axial strain rate [1/s], steps, final strain
H = sample.height
eps, history, writer = 0.0, [], FieldWriter(out, sample.mesh)
control = StepControl(dt_nominal=eps_end / n_steps)      # here the "time" is the axial strain
while eps < eps_end:
    step = control.next_dt(eps, eps_end)
    platens.top.value = -(eps + step) * H
    result = problem.solve(dt=step / rate)
    if not result.converged:
        problem.reject()
        say(f"  step to {100 * (eps + step):.3f} % failed ({result.reason_name}); cutting back")
        control.failed(eps, result.reason_name)
        continue
    problem.commit()
    control.succeeded(result.iterations)
    eps += step
    sigma_a = -force_on(problem, platens.top_facets, 1) / sample.width         # [Pa], < 0
    history.append((eps, sigma_a))
    say(f"eps_a {100 * eps:5.2f} %  sigma_a {sigma_a / 1e3:8.2f} kPa  newton {result.iterations} "
        f"({result.predictor})")
    if len(history) % 5 == 0:
        fields = problem.cell_averages(["eps_s", "mu_bar", "q"])
        writer.write([problem.u, *fields.values()], eps / rate)
writer.close()

# %% [markdown]
# ## Check against the material-point driver
# The sample deforms homogeneously, so each Gauss point must carry the stress of one material
# point driven along the same path: axial strain prescribed, lateral stress held at −105 kPa,
# εzz = 0.  The driver solves that path by its own small Newton on the law's tangent.

# %%
assert len(history) == n_steps, "a step was cut back: the driver below takes equal steps"
ref = driver.plane_strain(material.law, sigma_lateral=-105e3, sigma_axial0=-210e3, axial_rate=rate,
                          axial_strain=eps_end, n_steps=n_steps)
axial = np.array([s for _, s in history])
err = np.abs(axial - ref["stress"][:, 1]).max() / np.abs(ref["stress"][:, 1]).max()
say(f"platen stress against the material-point driver: max relative difference {err:.1e}")
say(f"wrote {out}/eps_s.xdmf, mu_bar.xdmf, q.xdmf, displacement.xdmf (open with ParaView's Xdmf3 "
    "reader)")
assert err < 1e-6, err
