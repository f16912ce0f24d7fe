"""Collapse loads with closed forms, built on the plugin API alone (own gmsh mesh, own boundary
conditions, own load loop — no scene code): the proof that the solver reaches limit loads.

The first two use the granular cone with constant friction μ and constant dilatancy β (the
rate-independent model: a perfectly plastic, non-associative cone).  In plane strain its limit
states obey Mohr–Coulomb with sin φ = `plane_strain_sin_phi(μ, β)` and Kp = (1 + sin φ)/(1 − sin φ)
(docs/model.md, "Stress ratios").

- `cavity`: a thick cylinder a <= r <= b of cohesionless soil under an outer pressure p_b,
  expanded from inside (quarter annulus, symmetry rollers, radial displacement prescribed on
  r = a).  Once the whole wall is plastic the stress is statically determinate: with σr the
  major and σθ = σr/Kp the minor stress, dσr/dr + (σr − σθ)/r = 0 gives
  p_a/p_b = (b/a)^((Kp − 1)/Kp).
- `active_wall`: Rankine's active thrust on a smooth vertical wall of height H retaining
  weightful soil (unit weight γ) under a surcharge q, the wall moved away from the soil:
  P_a = Ka (q H + γ H²/2), Ka = 1/Kp (smooth base and far side; geostatic K0 start).

- `punch`: Prandtl's punch, a smooth rigid strip footing of width B pressed into a weightless
  von Mises half-space (`MisesLaw`, no hardening): q_u = (2 + π) k, k = σy/√3 (at collapse the
  plastic flow is isochoric and σzz the in-plane mean, so Mises is Tresca with k = σy/√3).  A
  stress singularity at the footing's edge, and a second law through the same interface.

Each run returns the load–displacement history, the plateau against the closed form, Newton's
effort, and the ellipticity of the tangent at the end (`det_min`: the cone with β < μ is past
loss of ellipticity at collapse, by ∝ (μ − β)²; associative perfect plasticity sits on it).
`increments="varying"` halves and grows the displacement increment at fixed dt = 1 (the loop
of issue 12 that the old dt-scaled predictor broke); "proportional" takes equal increments.
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..errors import require
from ..material import Implex, Material, TableDilatancy
from ..material.evolution import plane_strain_sin_phi
from ..material.return_map import CONE

INNER, OUTER, BOTTOM_SYM, LEFT_SYM = 1, 2, 3, 4          # cavity facet groups
WALL, BASE, FAR, SURFACE = 1, 2, 3, 4                    # wall facet groups
FOOT, FREE, AXIS = 5, 6, 7                               # punch facet groups (also BASE, FAR)
PATTERN = (1.0, 1.0, 0.5, 0.5, 2.0, 1.0, 0.25, 2.0, 1.5, 0.5)   # "varying": increment factors
BT = {"snes_linesearch_type": "bt"}    # the punch's Newton overshoots at its edge's first yield
SCHEMES = ("implicit", "implex")       # the cone's integration: backward Euler, or IMPL-EX


def cone(E, mu=1.0, beta=0.0, nu=0.3):
    """Perfectly plastic cone: friction μ = β + μ̄ = `mu` and dilatancy β = `beta`, both constant
    (μ̄ = mu − beta; β from a two-row table)."""
    table = TableDilatancy(eps_s=(0.0, 1.0), beta=(beta, beta), source="constant")
    return Material(E=E, nu=nu, mu_l=mu - beta, mu_u=mu - beta, rate_star=1.0, dilatancy=table,
                    model="rate-independent")


def cone_law(E, mu, beta, scheme):
    """The `cone` as the problem's law: its backward-Euler law ("implicit") or `Implex` of it."""
    require("scheme", scheme, scheme in SCHEMES, f"one of {SCHEMES}")
    law = cone(E, mu, beta).law
    return Implex(law) if scheme == "implex" else law


def passive_coefficient(mu, beta):
    s = float(plane_strain_sin_phi(mu, beta))
    return (1.0 + s) / (1.0 - s)


def increments(n, kind):
    """n displacement increments summing to 1: equal, or varying by `PATTERN` (fixed dt)."""
    f = np.ones(n) if kind == "proportional" else np.resize(np.array(PATTERN), n)
    return f / f.sum()


# -- the thick cylinder ---------------------------------------------------------------------
def _annulus(a, b, h):
    def build():
        import gmsh

        gmsh.model.add("annulus")
        geo = gmsh.model.geo
        c = geo.addPoint(0, 0, 0, h)
        p = [geo.addPoint(x, y, 0, h) for x, y in ((a, 0), (b, 0), (0, b), (0, a))]
        lines = [geo.addLine(p[0], p[1]), geo.addCircleArc(p[1], c, p[2]),
                 geo.addLine(p[2], p[3]), geo.addCircleArc(p[3], c, p[0])]
        surf = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        for tag, line in ((BOTTOM_SYM, lines[0]), (OUTER, lines[1]), (LEFT_SYM, lines[2]),
                          (INNER, lines[3])):
            gmsh.model.addPhysicalGroup(1, [line], tag)
        gmsh.model.addPhysicalGroup(2, [surf], 1)
        _generate(gmsh)
    return build


def _generate(gmsh, extend_from_boundary=1):
    """Mesh the current model (Delaunay), setting every option the builders rely on: gmsh's
    options outlive its models, and the punch's 0 left every later cylinder and wall of the
    process far coarser than its h (the 2.5 mm cylinder: 167 cells for 2505)."""
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", extend_from_boundary)
    gmsh.option.setNumber("Mesh.Algorithm", 5)
    gmsh.model.mesh.generate(2)


def cavity(h=5e-3, E_over_p=1e4, mu=1.0, beta=0.5, a=0.05, b=0.1, p_b=100e3, steps=30,
           kind="proportional", stretch=8.0, law=None, closed=None, petsc_options=None, comm=None,
           scheme="implicit", law_of=None):
    """Expand the cavity of a thick cylinder to `stretch` × the elastic radial displacement at
    collapse; returns a dict (see `_summary`).  Lengths [m], pressures [Pa].  `law`: another
    law than the cone (with isotropic K, G, e.g. `MisesLaw`) and its collapse `closed` = p_a/p_b;
    `scheme`: the cone's integration (`SCHEMES`); `law_of`: as in `active_wall`."""
    import dolfinx.fem
    import ufl
    from mpi4py import MPI
    from petsc4py import PETSc

    from ..fem import PlasticityProblem, displacement_space
    from ..fem.mesh import from_gmsh

    comm = comm or MPI.COMM_WORLD
    mesh, _, facets = from_gmsh(_annulus(a, b, h), comm)
    V = displacement_space(mesh)
    fdim = mesh.topology.dim - 1
    g = dolfinx.fem.Function(V)                     # radial displacement δ on r = a
    inner = dolfinx.fem.locate_dofs_topological(V, fdim, facets.find(INNER))
    zero = PETSc.ScalarType(0.0)
    bcs = [dolfinx.fem.dirichletbc(g, inner), fixed_component(V, facets, 1, BOTTOM_SYM, zero),
           fixed_component(V, facets, 0, LEFT_SYM, zero)]
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facets)
    n = ufl.FacetNormal(mesh)
    mat = law or cone_law(E_over_p * p_b, mu, beta, scheme)
    if law_of is not None:
        mat = law_of(mat)
    problem = PlasticityProblem(V, mat, bcs, [(-p_b * n, ds(OUTER))],
                                initial_stress=[-p_b, -p_b, -p_b, 0.0], petsc_options=petsc_options)
    if law is None:
        kp = passive_coefficient(mu, beta)
        closed = (b / a) ** ((kp - 1.0) / kp)
    # the elastic thick-cylinder (plane strain) radial displacement at r = a for
    # Δp = (closed − 1) p_b
    G, lam = mat.G, mat.K - 2.0 * mat.G / 3.0
    compliance = 1.0 / (2 * G) + a * a / (b * b * 2 * (lam + G))
    u_el = (closed - 1.0) * p_b * a * b * b / (b * b - a * a) * compliance
    w = radial_indicator(V, facets.find(INNER))
    arc = comm.allreduce(dolfinx.fem.assemble_scalar(dolfinx.fem.form(-ufl.dot(w, n) * ds(INNER))))

    def set_delta(d):
        g.interpolate(lambda x: np.vstack([d * x[0] / a, d * x[1] / a]))

    def pressure_ratio():        # the radial reaction on r = a is p_a times the (discrete) arc
        return problem.virtual_work(w) / arc / p_b

    return _load_loop(problem, set_delta, pressure_ratio, stretch * u_el, steps, kind, closed,
                      {"problem": "cavity", "h_m": h, "E_over_p": E_over_p, "mu": mu, "beta": beta,
                       "scheme": scheme})


def fixed_component(V, facets, sub, tag, value):
    """Dirichlet condition: component `sub` of the displacement = `value` (a Constant or a
    number [m]) on the facets tagged `tag`."""
    import dolfinx.fem

    dofs = dolfinx.fem.locate_dofs_topological(V.sub(sub), V.mesh.topology.dim - 1,
                                               facets.find(tag))
    return dolfinx.fem.dirichletbc(value, dofs, V.sub(sub))


def radial_indicator(V, facets):
    """w = e_r on the dofs of `facets`, 0 elsewhere (both components; ranks agree)."""
    from ..fem.boundaries import boundary_indicator

    xy = V.tabulate_dof_coordinates()[:, :2]
    e_r = xy / np.linalg.norm(xy, axis=1)[:, None]
    w = boundary_indicator(V, facets, 0)
    wy = boundary_indicator(V, facets, 1)
    arr, ay = w.x.array.reshape(-1, 2), wy.x.array.reshape(-1, 2)
    arr[:, 0] *= e_r[:, 0]
    arr[:, 1] = ay[:, 1] * e_r[:, 1]
    return w


# -- Rankine's active wall --------------------------------------------------------------------
def _block(L, H, h):
    def build():
        import gmsh

        gmsh.model.add("block")
        geo = gmsh.model.geo
        p = [geo.addPoint(x, y, 0, h) for x, y in ((0, 0), (L, 0), (L, H), (0, H))]
        lines = [geo.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]     # base, far, surface, wall
        surf = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        for tag, line in ((BASE, lines[0]), (FAR, lines[1]), (SURFACE, lines[2]), (WALL, lines[3])):
            gmsh.model.addPhysicalGroup(1, [line], tag)
        gmsh.model.addPhysicalGroup(2, [surf], 1)
        _generate(gmsh)
    return build


def active_wall(h=0.25, E_over_p=1e4, mu=1.0, beta=0.5, H=2.0, L=4.0, gamma=18e3, q=20e3, steps=30,
                kind="proportional", stretch=30.0, petsc_options=None, comm=None,
                scheme="implicit", law_of=None):
    """Move a smooth wall (x = 0) away from the soil; returns a dict (see `_summary`) with the
    thrust over Rankine's.  E = E_over_p × the mean vertical stress; lengths [m], γ [N/m³];
    `scheme`: the cone's integration (`SCHEMES`); `law_of`: a function of the cone's law that
    returns the law to solve with (e.g. a `material.gradient.GradientLaw` of it)."""
    import dolfinx.fem
    import ufl
    from mpi4py import MPI
    from petsc4py import PETSc

    from ..fem import PlasticityProblem, displacement_space
    from ..fem.mesh import from_gmsh

    comm = comm or MPI.COMM_WORLD
    mesh, _, facets = from_gmsh(_block(L, H, h), comm)
    V = displacement_space(mesh)
    wall = dolfinx.fem.Constant(mesh, PETSc.ScalarType(0.0))
    zero = PETSc.ScalarType(0.0)
    bcs = [fixed_component(V, facets, 0, WALL, wall), fixed_component(V, facets, 1, BASE, zero),
           fixed_component(V, facets, 0, FAR, zero)]
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=facets)
    sv_mean = q + 0.5 * gamma * H
    mat = cone_law(E_over_p * sv_mean, mu, beta, scheme)
    if law_of is not None:
        mat = law_of(mat)
    kp = passive_coefficient(mu, beta)
    k0 = 1.0 - float(plane_strain_sin_phi(mu, beta))          # Jaky: between Ka and 1, below yield

    def geostatic(xy):
        sv = -(q + gamma * (H - xy[:, 1]))
        # σzz: the in-plane mean, where plane-strain plastic flow (β = 0) keeps it
        return np.column_stack([k0 * sv, sv, 0.5 * (1 + k0) * sv, np.zeros(len(sv))])

    problem = PlasticityProblem(V, mat, bcs, [(ufl.as_vector((0.0, -q)), ds(SURFACE))],
                                body_force=ufl.as_vector((0.0, -gamma)), initial_stress=geostatic,
                                petsc_options=petsc_options)
    rankine = (q * H + 0.5 * gamma * H * H) / kp
    at_rest = k0 * (q * H + 0.5 * gamma * H * H)
    # the order of the wall travel to the active state
    u_el = (at_rest - rankine) / H * H / (2.0 * mat.G)
    wall_facets = facets.find(WALL)

    def set_travel(d):
        wall.value = -d

    def thrust_ratio():          # the wall holds the soil with +P in x
        return problem.reaction(wall_facets, 0) / rankine

    return _load_loop(problem, set_travel, thrust_ratio, stretch * u_el, steps, kind, 1.0,
                      {"problem": "active_wall", "h_m": h, "E_over_p": E_over_p, "mu": mu,
                       "beta": beta, "thrust_at_rest_over_rankine": at_rest / rankine,
                       "scheme": scheme})


# -- Prandtl's punch -------------------------------------------------------------------------
def _half_space(b2, width, depth, h, h_edge):
    """The half (x >= 0) of a width × depth block under a footing on 0 <= x <= b2, graded from
    h_edge at the footing's edge to h."""
    def build():
        import gmsh

        gmsh.model.add("half_space")
        geo = gmsh.model.geo
        p = [geo.addPoint(x, y, 0, h)
             for x, y in ((0, -depth), (width, -depth), (width, 0), (b2, 0), (0, 0))]
        # base, far, free, foot, axis
        lines = [geo.addLine(p[i], p[(i + 1) % 5]) for i in range(5)]
        surf = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        for tag, line in zip((BASE, FAR, FREE, FOOT, AXIS), lines):
            gmsh.model.addPhysicalGroup(1, [line], tag)
        gmsh.model.addPhysicalGroup(2, [surf], 1)
        field = gmsh.model.mesh.field
        dist = field.add("Distance")
        field.setNumbers(dist, "PointsList", [p[3]])
        grade = field.add("Threshold")
        for key, value in (("InField", dist), ("SizeMin", h_edge), ("SizeMax", h),
                           ("DistMin", 0.04 * b2), ("DistMax", 3.0 * b2)):
            field.setNumber(grade, key, value)
        field.setAsBackgroundMesh(grade)
        _generate(gmsh, extend_from_boundary=0)
    return build


def punch(h=0.2, h_edge=0.02, E_over_p=1e3, B=1.0, sigma_y=100e3, nu=0.3, steps=30,
          kind="proportional", stretch=12.0, petsc_options=None, comm=None):
    """Press a smooth rigid footing (width B [m], half modelled) into a 3B × 2.5B half-space
    to `stretch` × its elastic settlement at collapse; returns a dict (see `_summary`) with the
    mean footing pressure over (2 + π) σy/√3.  E = E_over_p × σy [Pa]; h, h_edge [m]."""
    import dolfinx.fem
    from mpi4py import MPI
    from petsc4py import PETSc

    from ..fem import PlasticityProblem, displacement_space
    from ..fem.mesh import from_gmsh
    from ..material.mises import MisesLaw

    comm = comm or MPI.COMM_WORLD
    b2 = 0.5 * B
    mesh, _, facets = from_gmsh(_half_space(b2, 3.0 * B, 2.5 * B, h, h_edge), comm)
    V = displacement_space(mesh)
    settle = dolfinx.fem.Constant(mesh, PETSc.ScalarType(0.0))
    zero = PETSc.ScalarType(0.0)
    # smooth: ux free under it
    bcs = [fixed_component(V, facets, 1, FOOT, settle),
           fixed_component(V, facets, 0, AXIS, zero), fixed_component(V, facets, 1, BASE, zero),
           fixed_component(V, facets, 0, FAR, zero)]
    law = MisesLaw(E=E_over_p * sigma_y, nu=nu, sigma_y=sigma_y)
    problem = PlasticityProblem(V, law, bcs, petsc_options=petsc_options)
    q_u = (2.0 + math.pi) * sigma_y / math.sqrt(3.0)
    foot = facets.find(FOOT)

    def set_settlement(d):
        settle.value = -d

    def pressure_ratio():        # the footing pushes down: the reaction in y is −q b2
        return -problem.reaction(foot, 1) / b2 / q_u

    return _load_loop(problem, set_settlement, pressure_ratio, stretch * q_u * B / law.E, steps,
                      kind, 1.0, {"problem": "punch", "h_m": h_edge, "E_over_p": E_over_p})


# -- the load loop, as a user writes it ---------------------------------------------------------
def _load_loop(problem, set_boundary, measure, travel, steps, kind, closed, info):
    """Step the boundary data through `increments(steps, kind)` × travel at dt = 1 with
    commit/reject; a failed step halves its increment (counted), a converged one doubles it
    again up to the loop's own; the run gives up after 8 × `steps` failures."""
    t0 = time.perf_counter()
    history, its, failed, d = [(0.0, measure())], [], 0, 0.0
    for inc in increments(steps, kind) * travel:
        target, step = d + inc, inc
        while d < target * (1 - 1e-12) and failed <= 8 * steps:
            set_boundary(min(d + step, target))
            res = problem.solve(1.0)
            if not res.converged:
                problem.reject()
                failed += 1
                step *= 0.5
                continue
            problem.commit()
            d = min(d + step, target)
            step = min(2.0 * step, inc)
            its.append(res.iterations)
            history.append((d, measure()))
    wall = time.perf_counter() - t0
    return _summary(history, its, failed, closed, wall, {**info, "det_min": _ellipticity(problem)})


def _ellipticity(problem):
    """min over the yielding points of min_n det A(n) / max_n det A(n) at the last committed
    step (acoustic tensor of the consistent tangent): < 0 means the rate problem has lost
    ellipticity there — a band is admissible and the discrete solution depends on the mesh."""
    from mpi4py import MPI

    from ..analysis.acoustic import localization

    upd = problem.committed
    # flowing: on the cone (granular; the apex has no tangent) or a Mises point's flow
    plastic = upd.fields["regime"] == CONE if "regime" in upd.fields else upd.fields["plastic"] > 0
    det = localization(upd.tangent[plastic])["det_min"] if plastic.any() else np.array([np.inf])
    return float(problem.comm.allreduce(float(np.min(det)), op=MPI.MIN))


def _summary(history, its, failed, closed, wall, info):
    d, load = np.array(history).T
    plateau = load[-1]
    return {**info, "closed_form": closed, "plateau": plateau, "error": plateau / closed - 1.0,
            "last_change": abs(load[-1] - load[-2]) / abs(load[-1]), "steps": len(its),
            "failed_steps": failed, "mean_iterations": float(np.mean(its)) if its else math.nan,
            "max_iterations": int(max(its)) if its else 0, "wall_time_s": wall,
            "history": [(float(a), float(b)) for a, b in zip(d, load)]}
