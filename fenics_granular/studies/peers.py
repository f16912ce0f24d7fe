"""Our side of `bench peers`: the peer's thick cylinder through the public API (`MisesLaw`,
`PlasticityProblem`), with the closed forms it is checked against.

The problem (bleyerj/comet-fenicsx, tours/nonlinear_problems/plasticity): a quarter of a
plane-strain cylinder Ri = 1 m <= r <= Re = 1.3 m, symmetry rollers on x = 0 and y = 0, an
internal pressure q ramped in 20 steps t_k = (1.1 k/20)^½ × q_lim, von Mises with linear
hardening (E = 70 GPa, ν = 0.3, σ0 = 250 MPa, tangent modulus Et = E/100, so H = E Et/(E − Et)),
P2 displacement, 3 Gauss points per triangle, Newton with MUMPS LU until ‖r‖ <= 1e-6 ‖r0‖.

`pressure_ramp` runs that loop the peer's way.  The peer's first iteration of a step solves with
the consistent tangent of the last converged state, which is our "tangent" predictor, so a
step's iterations are SNES's plus that one.  The stopping test is the peer's, ‖r‖ <= tol ‖r0‖
with r0 the residual at the last converged displacement under the new load: our absolute
`problem.atol` is set to it each step and the force-scaled and SNES-relative tests are off.
`collapse` switches hardening off and
drives the inner radius outward instead (pressure control has no solution past q_lim), so
the pressure levels off at the perfectly plastic limit q_lim = (2/√3) σ0 ln(Re/Ri).
`elastic_limit` is the pressure of first yield at r = Ri (Lamé, plane strain, σz = ν(σr + σθ)).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..errors import require
from .limit_loads import fixed_component, radial_indicator

RI, RE = 1.0, 1.3                                 # radii [m]
E, NU, SIGMA0 = 70e9, 0.3, 250e6                  # [Pa], [-], [Pa]
ET = E / 100.0                                    # tangent modulus [Pa]
H_HARDENING = E * ET / (E - ET)                   # hardening modulus of q = σ0 + H εp [Pa]
BOTTOM, LEFT, INNER, OUTER = 1, 2, 3, 4           # facet groups: y = 0, x = 0, r = Ri, r = Re
PUBLISHED_H = 0.2                                 # the peer's mesh size [m]
STEPS, TOP, TOL, MAX_IT = 20, 1.1, 1e-6, 200      # the peer's load steps, tolerance, Newton cap


def q_lim(sigma0=SIGMA0, ri=RI, re=RE):
    """Collapse pressure of the perfectly plastic cylinder [Pa]."""
    return 2.0 / math.sqrt(3.0) * sigma0 * math.log(re / ri)


def elastic_limit(sigma0=SIGMA0, nu=NU, ri=RI, re=RE):
    """Pressure of first yield (at r = Ri) [Pa]: q² = 3B²/r⁴ + (1 − 2ν)² A² with Lamé's
    σr,θ = A ∓ B/r², A = p Ri²/(Re² − Ri²), B = p Ri² Re²/(Re² − Ri²)."""
    return sigma0 * (re ** 2 - ri ** 2) / math.sqrt(3.0 * re ** 4 + (1.0 - 2.0 * nu) ** 2 * ri ** 4)


def elastic_inner_displacement(p, nu=NU, e=E, ri=RI, re=RE):
    """Radial displacement of r = Ri under the elastic pressure p [m] (plane strain)."""
    k = p * ri ** 2 / (re ** 2 - ri ** 2)
    return (1.0 + nu) / e * k * ((1.0 - 2.0 * nu) * ri + re ** 2 / ri)


def load_steps(steps=STEPS, top=TOP):
    """The peer's load factors t_k = (top k/steps)^½, k = 1..steps (q = t q_lim)."""
    return np.sqrt(np.linspace(0.0, top, steps + 1)[1:])


def _quarter_annulus(h):
    def build():
        import gmsh

        gmsh.model.add("cylinder")
        geo = gmsh.model.geo
        c = geo.addPoint(0, 0, 0)
        p = [geo.addPoint(x, y, 0) for x, y in ((RI, 0), (RE, 0), (0, RE), (0, RI))]
        lines = [geo.addLine(p[0], p[1]), geo.addCircleArc(p[1], c, p[2]),
                 geo.addLine(p[2], p[3]), geo.addCircleArc(p[3], c, p[0])]
        surf = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        # the peer's sizing: min = max = h, gmsh's default (frontal-Delaunay) algorithm
        gmsh.option.setNumber("Mesh.CharacteristicLengthMin", h)
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", h)
        gmsh.model.addPhysicalGroup(2, [surf], 1)
        for tag, line in zip((BOTTOM, OUTER, LEFT, INNER), lines):
            gmsh.model.addPhysicalGroup(1, [line], tag)
        gmsh.model.mesh.generate(2)
    return build


def cylinder_mesh(h=PUBLISHED_H, comm=None):
    """(mesh, facet tags) of the quarter cylinder at element size h [m], as the peer meshes it."""
    from mpi4py import MPI

    from ..fem import from_gmsh

    require("h", h, isinstance(h, (int, float)) and 0 < h <= 0.3, "in (0, 0.3] (m)")
    mesh, _, facets = from_gmsh(_quarter_annulus(h), comm or MPI.COMM_WORLD)
    return mesh, facets


def _rollers(V, facets):
    from petsc4py import PETSc

    zero = PETSc.ScalarType(0.0)
    return [fixed_component(V, facets, 0, LEFT, zero), fixed_component(V, facets, 1, BOTTOM, zero)]


def _inner_point_dof(V):
    """Local index of the x-dof at (Ri, 0) on the rank that owns it, else None."""
    n_owned = V.dofmap.index_map.size_local
    xy = V.tabulate_dof_coordinates()[:n_owned, :2]
    hit = np.flatnonzero(np.hypot(xy[:, 0] - RI, xy[:, 1]) < 1e-10)
    return int(hit[0]) * 2 if len(hit) else None


def _owned_value(comm, u, dof):
    """u.x.array[dof] from the rank that owns `dof` (None elsewhere), on every rank."""
    found = comm.allgather(None if dof is None else float(u.x.array[dof]))
    return next(v for v in found if v is not None)


def pressure_ramp(mesh, facets, hardening=H_HARDENING, steps=STEPS, top=TOP, tol=TOL):
    """The peer's loop through our API → dict: load factors, inner displacements u_x(Ri, 0)
    [m], Newton iterations per step, converged flags, dofs, wall [s] of the solves and its
    split (constitutive, assembly, rest: the linear solve and SNES) summed over the steps, and
    r0_wall [s]: the residual evaluations that give the peer's ‖r0‖ (not in wall)."""
    import dolfinx.fem
    import ufl
    from petsc4py import PETSc

    from ..fem import PlasticityProblem, compat, displacement_space
    from ..material.mises import MisesLaw

    V = displacement_space(mesh)
    q = dolfinx.fem.Constant(mesh, PETSc.ScalarType(0.0))
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facets)
    n = ufl.FacetNormal(mesh)
    law = MisesLaw(E=E, nu=NU, sigma_y=SIGMA0, H=hardening)
    opts = {"snes_rtol": 0.0, "snes_max_it": MAX_IT - 1}
    problem = PlasticityProblem(V, law, _rollers(V, facets), [(-q * n, ds(INNER))],
                                quadrature_degree=2, petsc_options=opts)
    problem.rtol = 0.0
    x = compat.petsc_vec(problem.u).copy()
    dof = _inner_point_dof(V)
    out = {"t": [], "u": [], "iterations": [], "converged": [], "wall": 0.0, "r0_wall": 0.0,
           "times": {"constitutive": 0.0, "assembly": 0.0, "solve": 0.0},
           "dofs": V.dofmap.index_map.size_global * V.dofmap.index_map_bs}
    for t in load_steps(steps, top):
        q.value = t * q_lim()
        t0 = time.perf_counter()
        problem.atol = tol * problem.residual(x).norm()       # the peer's ‖r0‖ at u_n
        out["r0_wall"] += time.perf_counter() - t0
        t0 = time.perf_counter()
        res = problem.solve(1.0, predictor="tangent")
        out["wall"] += time.perf_counter() - t0
        for key in out["times"]:
            out["times"][key] += res.times.get(key, 0.0)
        out["iterations"].append(res.iterations + 1)
        out["converged"].append(res.converged)
        if not res.converged:
            break
        problem.commit()
        out["t"].append(float(t))
        out["u"].append(_owned_value(problem.comm, problem.u, dof))
        compat.petsc_vec(problem.u).copy(x)
    x.destroy()
    return out


def collapse(mesh, facets, steps=20, stretch=6.0):
    """Hardening off, the inner radius driven outward to `stretch` × its elastic displacement
    at q_lim in equal steps → dict: pressures [Pa] (radial reaction on r = Ri over its
    discrete arc), the plateau (last one) and its error against q_lim."""
    import dolfinx.fem
    import ufl

    from ..fem import PlasticityProblem, displacement_space
    from ..material.mises import MisesLaw

    V = displacement_space(mesh)
    g = dolfinx.fem.Function(V)
    inner = facets.find(INNER)
    wall = dolfinx.fem.dirichletbc(g, dolfinx.fem.locate_dofs_topological(V, 1, inner))
    law = MisesLaw(E=E, nu=NU, sigma_y=SIGMA0)
    problem = PlasticityProblem(V, law, [wall] + _rollers(V, facets), quadrature_degree=2)
    w = radial_indicator(V, inner)
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facets)
    n = ufl.FacetNormal(mesh)
    arc_form = dolfinx.fem.form(-ufl.dot(w, n) * ds(INNER))
    arc = mesh.comm.allreduce(dolfinx.fem.assemble_scalar(arc_form))
    pressures = []
    for d in np.linspace(0.0, stretch * elastic_inner_displacement(q_lim()), steps + 1)[1:]:
        g.interpolate(lambda x, d=d: np.vstack([d * x[0] / RI, d * x[1] / RI]))
        res = problem.solve(1.0)
        if not res.converged:
            break
        problem.commit()
        pressures.append(problem.virtual_work(w) / arc)
    plateau = pressures[-1] if pressures else math.nan
    return {"pressures": pressures, "plateau": plateau, "error": plateau / q_lim() - 1.0,
            "steps": len(pressures)}
