# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A biaxial test of your own with the gradient-regularised sand
#
# This demo is what a user writes for a problem that is not one of the packaged scenes: a
# 50 × 100 mm plane-strain sample (the scene's is 80 × 140 mm) of the paper's dense sand (§4.2)
# with the internal length of `docs/internal_length.md` — the friction gains g (εs − ε̄), with
# ε̄ − ℓ²∇²ε̄ = εs solved beside the displacement.  Everything is built here with the public
# API: the gmsh geometry, the boundary conditions, a weak square of our own at the bottom-left
# corner that triggers one band, the load loop with cut-backs and a line per step, XDMF output
# including the nonlocal field ε̄, and at the end the peak load and the band's width.
#
# Run it from the repository's root, serially or on two ranks:
#
#     PYTHONPATH=. python3 demos/own_loop_gradient.py --mesh-size 4 --out results/own
#     PYTHONPATH=. mpirun -n 2 python3 demos/own_loop_gradient.py --mesh-size 1 --out results/own
#
# Units follow the command line of the package: lengths on the command line in mm, SI inside
# (m, Pa, N per metre of thickness).  The default 4 mm mesh runs in under a minute on one core
# but does not resolve ℓ = 1.2 mm (the problem warns, naming both sizes): for a band whose width
# is the model's and not the mesh's, take `--mesh-size 1` (h ≤ ℓ).

# %%
import argparse
import csv
import dataclasses
import json
import tomllib
from functools import partial
from pathlib import Path

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.mesh
import fenics_granular
from fenics_granular import (FieldWriter, GradientLaw, Material, PlasticityProblem, StepControl,
                             boundary_facets, dirichlet_at, dirichlet_on, displacement_space,
                             force_on, from_gmsh, pressure_on)
from fenics_granular.analysis.band import in_band
from fenics_granular.fem.petsc_options import options_from_argv

comm = MPI.COMM_WORLD
say = partial(print, flush=True) if comm.rank == 0 else (lambda *args, **kw: None)

parser = argparse.ArgumentParser(description="A biaxial test with the gradient-regularised sand")
parser.add_argument("--mesh-size", type=float, default=4.0, metavar="MM", help="element size")
parser.add_argument("--out", default="demo-output/own_loop_gradient", help="output folder")
parser.add_argument("--axial-strain", type=float, default=6.0, metavar="PERCENT")
parser.add_argument("--steps", type=int, default=60, help="nominal load steps")
parser.add_argument("--law", choices=("gradient", "local"), default="gradient")
parser.add_argument("--imperfection", choices=("weak-square", "none"), default="weak-square")
parser.add_argument("--length", type=float, default=None, metavar="MM",
                    help="internal length (default: the gradient scene's)")
parser.add_argument("--g", type=float, default=None, help="gradient modulus (default: scene's)")
parser.add_argument("petsc", nargs="*", help="PETSc options after `--`, e.g. -- -snes_rtol 1e-12")
args = parser.parse_args()

# %% [markdown]
# ## The sand and the law
# The paper's §4.2 sand (E = 40 MPa, ν = 0.2, μ̄l = 1.15, μ̄u = 1.5, ε̇s* = 1, the dilation
# table of Fig 13) is the `[material]` table of the packaged scene file, and ℓ and g are its
# `[gradient]` table (ℓ = 1.2 mm, g = 24).  `Material.from_dict` reads such a table (the table
# file's path is relative to the scene's folder).  `GradientLaw` wraps the cone of the
# material's model variant (`Material.law`) with the gradient friction.  The weak square is the
# same sand with μ̄l lowered to 1.10, wrapped in the same way.

# %%
scene = Path(fenics_granular.__file__).parent / "scenes/plane_strain/plane_strain_gradient.toml"
table = tomllib.loads(scene.read_text())
sand = Material.from_dict(table["material"], base_dir=scene.parent)
weak = dataclasses.replace(sand, mu_l=1.10)
length = 1e-3 * (args.length or table["gradient"]["length_mm"])     # ℓ [m]
g = args.g or table["gradient"]["g"]                                   # [-]


def law_of(material):
    """The law of one material: the cone alone, or with the gradient friction."""
    return GradientLaw(material.law, length, g) if args.law == "gradient" else material.law


say(f"{comm.size} rank(s); {sand.model} sand, E = {sand.E / 1e6:g} MPa, mu_l = {sand.mu_l}; law "
    + (f"gradient, l = {1e3 * length:g} mm, g = {g:g}" if args.law == "gradient" else "local"))

# %% [markdown]
# ## The mesh: our own gmsh rectangle
# `from_gmsh(build)` runs `build()` on rank 0 and distributes the mesh.  We mesh with gmsh's
# Delaunay algorithm (5): its default, Frontal-Delaunay, grows rows of triangles at ±60°, a
# direction a shear band likes to follow.  The boundary parts are located by coordinates
# below, so only the cells need a physical group.

# %%
W, H, h = 0.05, 0.10, 1e-3 * args.mesh_size        # [m]


def build():
    import gmsh

    gmsh.model.add("biaxial")
    gmsh.model.occ.addRectangle(0.0, 0.0, 0.0, W, H)
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [1], 1)
    gmsh.option.setNumber("Mesh.Algorithm", 5)
    gmsh.option.setNumber("Mesh.CharacteristicLengthMax", h)
    gmsh.model.mesh.generate(2)


mesh, _, _ = from_gmsh(build)
V = displacement_space(mesh)                       # P2: P1 triangles lock under plastic flow
n_dofs = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
say(f"mesh {args.mesh_size:g} mm: {mesh.topology.index_map(2).size_global} triangles, "
    f"{n_dofs} displacement dofs")

# %% [markdown]
# ## The imperfection: a weak square at a corner
# The cells whose midpoints lie in the 5 × 5 mm square at the bottom-left corner get the weak
# sand (a square of side h on a mesh coarser than 5 mm, so that it holds a cell).  From a
# corner only one band direction points into the sample, so one band crosses it.  A zone is a
# pair (local cell indices, law); ghost cells are included so that every rank evaluates the
# same law on the cells it shares.

# %%
n_local = mesh.topology.index_map(2).size_local + mesh.topology.index_map(2).num_ghosts
mid = dolfinx.mesh.compute_midpoints(mesh, 2, np.arange(n_local, dtype=np.int32))
side = max(5e-3, h)                                # [m]
flaw = np.flatnonzero((mid[:, 0] < side) & (mid[:, 1] < side)).astype(np.int32)
zones = [(flaw, law_of(weak))] if args.imperfection == "weak-square" else []
say(f"weak square: {comm.allreduce(len(flaw) if zones else 0)} local cells (ghosts counted)")

# %% [markdown]
# ## Boundary conditions and the initial state
# Smooth rigid platens: the bottom holds uy = 0, the top prescribes uy through the Constant
# that `dirichlet_on` returns, and the corner (0, 0) is pinned in x (`dirichlet_at`) to remove
# the rigid translation.  A constant lateral pressure σr = 105 kPa acts on both sides
# (`pressure_on` pushes into the body for p > 0).  The sample starts consolidated:
# σxx = σzz = −105 kPa, σyy = −210 kPa (Mandel row [xx, yy, zz, √2 xy], tension positive), in
# equilibrium with the lateral pressure and the platens' reaction.

# %%
sigma_r, sigma_a0 = -105e3, -210e3                 # [Pa]
bottom = boundary_facets(mesh, lambda x: np.isclose(x[1], 0.0))
top = boundary_facets(mesh, lambda x: np.isclose(x[1], H))
sides = [boundary_facets(mesh, lambda x, x0=x0: np.isclose(x[0], x0)) for x0 in (0.0, W)]
bc_bottom, _ = dirichlet_on(V, bottom, component=1)
bc_top, u_top = dirichlet_on(V, top, component=1)
bc_pin, _ = dirichlet_at(V, (0.0, 0.0), component=0)
loads = [pressure_on(mesh, side, -sigma_r)[1] for side in sides]
problem = PlasticityProblem(V, law_of(sand), [bc_bottom, bc_top, bc_pin], loads,
                            initial_stress=[sigma_r, sigma_a0, sigma_r, 0.0], zones=zones,
                            petsc_options=options_from_argv(args.petsc), check_options=True)

# %% [markdown]
# ## A first step that must be elastic
# Before the loop we take one step to half the first-yield strain and check it.  With the
# lateral stress held and εzz = 0, an axial stress increment −s gives σ = (σr, σa0 − s,
# σr − ν s), and the platen stress grows by E/(1 − ν²) Δεa as long as q + μ p < 0, μ = μ̄l at
# rest (β(0) = 0).  The yield increment s is the root of q + μ̄l p = 0 (bisection).


# %%
def first_yield_strain(material):
    """Axial strain [-] at first yield of the homogeneous sample, from the consolidated state."""
    def f(s):
        sx, sy, sz = sigma_r, sigma_a0 - s, sigma_r - material.nu * s
        q = np.sqrt(0.5 * ((sx - sy)**2 + (sy - sz)**2 + (sz - sx)**2))
        return q + material.mu_l * (sx + sy + sz) / 3.0
    lo, hi = 0.0, 10.0 * abs(sigma_a0)
    assert f(lo) < 0.0 < f(hi)
    for _ in range(200):
        lo, hi = (lo, 0.5 * (lo + hi)) if f(0.5 * (lo + hi)) > 0.0 else (0.5 * (lo + hi), hi)
    return lo * (1.0 - material.nu**2) / material.E


rate = 0.085 / 40.0                                # axial strain per time unit
eps_y = first_yield_strain(weak if zones else sand)
eps = 0.5 * eps_y
u_top.value = -eps * H
result = problem.solve(dt=eps / rate)
assert result.converged, result.reason_name
problem.commit()
sigma_a = -force_on(problem, top, 1) / W          # [Pa], < 0 in compression
closed = sigma_a0 - sand.E / (1.0 - sand.nu**2) * eps
err = abs(sigma_a - closed) / abs(closed - sigma_a0)
say(f"first yield at eps_a = {100 * eps_y:.3f} %; the elastic step to {100 * eps:.3f} % against "
    f"E/(1 - nu^2): relative difference {err:.1e}")
assert err < 1e-8, err
rows = [(0.0, sigma_a0, 0), (eps, sigma_a, result.iterations)]

# %% [markdown]
# ## The load loop
# The top platen moves down at the scene's axial rate: 8.5 % over 40 units of the time in
# which ε̇s* is given (the "pseudo" time scale of `docs/plane_strain.md`), so dt =
# Δεa / ε̇a sets the plastic rates of the rate-dependent friction.  Each step sets the platen,
# solves [u, ε̄] in one Newton, and commits only a converged step; a failed one is rejected
# and `StepControl` halves the step (it grows back after easy steps).  `force_on` is the force
# with which the platen pushes into the sample [N/m], so σa = −F/W (tension positive).

# %%
eps_end = args.axial_strain / 100.0
control = StepControl(dt_nominal=eps_end / args.steps, easy_iterations=6)
out = Path(args.out)
writer = FieldWriter(out, mesh)
every = max(1, args.steps // 12)                   # about a dozen XDMF frames


def write_frame(t):
    """Displacement, cell averages of the laws' fields and, with the gradient law, ε̄ itself
    (a P1 nodal Function: `problem.field.function`)."""
    fields = problem.cell_averages(["eps_s", "rate", "mu_bar"])
    nonlocal_field = [problem.field.function] if problem.field is not None else []
    writer.write([problem.u, *fields.values(), *nonlocal_field], t)


steps = cuts = 0
write_frame(eps / rate)
while eps < eps_end - 1e-12:
    d_eps = control.next_dt(eps, eps_end)
    u_top.value = -(eps + d_eps) * H
    result = problem.solve(dt=d_eps / rate)
    if not result.converged:
        problem.reject()
        say(f"  step to {100 * (eps + d_eps):.3f} % failed ({result.reason_name}); cutting back")
        control.failed(eps, result.reason_name)
        cuts += 1
        continue
    problem.commit()
    control.succeeded(result.iterations)
    eps, steps = eps + d_eps, steps + 1
    force = force_on(problem, top, 1)              # [N/m], > 0 in compression
    rows.append((eps, -force / W, result.iterations))
    say(f"step {steps:3d}  eps_a {100 * eps:6.3f} %  sigma1/sigma3 {force / W / -sigma_r:6.4f}  "
        f"F {force / 1e3:8.3f} kN/m  newton {result.iterations}")
    if steps % every == 0 or eps >= eps_end - 1e-12:
        write_frame(eps / rate)
writer.close()

# %% [markdown]
# ## What the mechanics user wants: the peak and the band
# The peak platen force and σ1/σ3 = σa/σr come from the history.  The band at the end is the
# set of cells whose plastic shear rate exceeds twice the area-weighted mean (the scenes'
# definition); its angle is the principal axis of their area-weighted second moment and its
# width that of a straight top-hat band with the same moment across it (√(12 λmin)).  The
# cell data (DG0 dofs: one per cell, at its midpoint) are gathered on rank 0.


# %%
def gathered_cells():
    """(midpoints (n, 2) [m], areas (n,) [m²], shear rate (n,)) of all cells, on rank 0."""
    rate_dg = problem.cell_averages(["rate"])["rate"]
    V0 = rate_dg.function_space
    n = V0.dofmap.index_map.size_local
    areas = dolfinx.fem.petsc.assemble_vector(
        dolfinx.fem.form(ufl.TestFunction(V0) * ufl.dx))
    areas.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    local = (V0.tabulate_dof_coordinates()[:n, :2], areas.array[:n].copy(),
             rate_dg.x.array[:n].copy())
    parts = comm.gather(local, root=0)
    return [np.concatenate(p) for p in zip(*parts)] if comm.rank == 0 else None


def band(points, areas, shear_rate, k=2.0):
    """Angle [deg from horizontal], width [m] and area fraction of the cells above k x mean."""
    inside = in_band(shear_rate, areas, k)        # the scenes' criterion
    if inside.sum() < 3:                           # uniform flow: no band
        return np.nan, np.nan, 0.0
    x, a = points[inside], areas[inside]
    d = x - np.average(x, axis=0, weights=a)
    lam, vec = np.linalg.eigh((a[:, None, None] * d[:, :, None] * d[:, None, :]).sum(0) / a.sum())
    angle = np.degrees(np.arctan2(abs(vec[1, 1]), abs(vec[0, 1])))
    return angle, np.sqrt(12.0 * lam[0]), a.sum() / areas.sum()


history = np.array(rows)
i_peak = int(np.argmax(-history[:, 1]))
cells = gathered_cells()
points = problem.point_fields()                    # this rank's Gauss points: reduce over ranks
gap = comm.allreduce(np.abs(points["eps_s_nonlocal"] - points["eps_s"]).max()
                     if "eps_s_nonlocal" in points else 0.0, op=MPI.MAX)
eps_s_max = comm.allreduce(points["eps_s"].max(), op=MPI.MAX)
if comm.rank == 0:
    angle, width, fraction = band(*cells)
    summary = {"law": args.law, "mesh_size_mm": args.mesh_size, "imperfection": args.imperfection,
               "length_mm": 1e3 * length, "g": g, "steps": steps, "cut_backs": cuts,
               "newton_mean": float(history[2:, 2].mean()),
               "peak_sigma1_sigma3": float(history[i_peak, 1] / sigma_r),
               "peak_force_kN_per_m": float(-history[i_peak, 1] * W / 1e3),
               "peak_axial_strain": float(history[i_peak, 0]),
               "band_angle_deg": None if np.isnan(angle) else float(angle),
               "band_width_mm": None if np.isnan(width) else float(1e3 * width),
               "band_area_fraction": float(fraction), "max_eps_s": eps_s_max,
               "max_abs_eps_bar_minus_eps_s": gap}
    with open(out / "history.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["eps_a", "sigma_a_Pa", "newton"])
        w.writerows([[repr(e), repr(s), int(n)] for e, s, n in rows])
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    say(f"peak: sigma1/sigma3 = {summary['peak_sigma1_sigma3']:.4f}, platen force "
        f"{summary['peak_force_kN_per_m']:.3f} kN/m at eps_a = {100 * history[i_peak, 0]:.2f} %")
    in_l = f" ({width / length:.1f} l)" if args.law == "gradient" else ""
    say(f"band at the end: {angle:.1f} deg from horizontal, {1e3 * width:.1f} mm wide{in_l}, "
        f"{100 * fraction:.1f} % of the sample" if fraction else
        "no band at the end (the shear rate is nowhere twice its mean)")
    say(f"{steps} steps, {cuts} cut-backs, {summary['newton_mean']:.2f} Newton iterations per "
        f"step; max eps_s {eps_s_max:.4f}, max |eps_bar - eps_s| at the points {gap:.2e}")
    say(f"wrote {out}/history.csv, summary.json and XDMF: displacement, eps_s, rate, mu_bar"
        + (", eps_s_nonlocal (the field eps_bar)" if args.law == "gradient" else ""))
