"""The boundary helpers on a footing-like problem: a block on a rough base between smooth
walls, a uniform pressure on a pad of its top.  In the elastic range the force on each support
is the load's resultant to round-off (global equilibrium of the discrete problem), with the sign
of `force_on` (> 0 pushing into the body); every helper refuses bad input by name."""
import numpy as np
import pytest

from fenics_granular import (MisesLaw, ParameterError, PlasticityProblem, boundary_facets,
                             dirichlet_at, dirichlet_on, displacement_space, force_on,
                             lateral_pressure, pressure_on, rectangle_sample, traction_on)

pytestmark = pytest.mark.dolfinx
W, H, B = 2.0, 1.0, 0.5               # block width, height, pad width [m]


def _block():
    sample = rectangle_sample(W, H, h=0.25)
    mesh = sample.mesh
    parts = {"base": lambda x: np.isclose(x[1], 0.0),
             "walls": lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], W),
             "pad": lambda x: np.isclose(x[1], H) & (np.abs(x[0] - W / 2) <= B / 2 + 1e-9)}
    return sample, {k: boundary_facets(mesh, m) for k, m in parts.items()}


def _problem(sample, facets, loads):
    V = displacement_space(sample.mesh)
    base, _ = dirichlet_on(V, facets["base"])                         # ux = uy = 0
    walls, _ = dirichlet_on(V, facets["walls"], component=0)           # smooth: ux = 0
    law = MisesLaw(E=10e6, nu=0.3, sigma_y=1e9)                       # elastic in this range
    return PlasticityProblem(V, law, [base, walls], loads)


def test_force_on_the_supports_is_the_load_resultant():
    sample, facets = _block()
    q, load = pressure_on(sample.mesh, facets["pad"], 20e3)
    problem = _problem(sample, facets, [load])
    for pressure in (20e3, 50e3):                         # the Constant changes between steps
        q.value = pressure
        assert problem.solve(dt=1.0).converged           # no time scale: dt = 1 per step
        problem.commit()
        resultant = pressure * B                          # [N/m], pushing down into the block
        assert force_on(problem, facets["base"], 1) == pytest.approx(resultant, rel=1e-9)
        # the base faces −y: force_on is +reaction there
        assert problem.reaction(facets["base"], 1) == pytest.approx(resultant, rel=1e-9)
        left = boundary_facets(sample.mesh, lambda x: np.isclose(x[0], 0.0))
        right = boundary_facets(sample.mesh, lambda x: np.isclose(x[0], W))
        f_left, f_right = force_on(problem, left, 0), force_on(problem, right, 0)
        assert f_left > 0 and f_left == pytest.approx(f_right, rel=1e-4)   # (an asymmetric mesh)
        # no horizontal load: the supports' x-forces cancel (each dof once: the union of the parts)
        held = np.concatenate([facets["base"], facets["walls"]])
        assert abs(problem.reaction(held, 0)) < 1e-9 * resultant


def test_a_traction_vector_and_the_lateral_pressure_share_one_tagging():
    sample, facets = _block()
    t, load = traction_on(sample.mesh, facets["pad"], [5e3, -20e3])
    _, sides = lateral_pressure(sample, 0.0)              # the sample's own sides, same tagging
    problem = _problem(sample, facets, [load, *sides])
    assert problem.solve(dt=1.0).converged
    problem.commit()
    assert force_on(problem, facets["base"], 1) == pytest.approx(20e3 * B, rel=1e-9)
    held = np.concatenate([facets["base"], facets["walls"]])    # each dof once (the corners)
    assert problem.reaction(held, 0) == pytest.approx(-5e3 * B, rel=1e-9)   # the shear taken back
    assert np.allclose(t.value, [5e3, -20e3])


def test_the_top_platen_sign():
    """A displaced top (a platen) pressing down: force_on > 0 there, reaction < 0."""
    sample, facets = _block()
    V = displacement_space(sample.mesh)
    top_f = boundary_facets(sample.mesh, lambda x: np.isclose(x[1], H))
    bcs = [dirichlet_on(V, facets["base"])[0], dirichlet_on(V, top_f, -1e-3, component=1)[0]]
    problem = PlasticityProblem(V, MisesLaw(E=10e6, nu=0.3, sigma_y=1e9), bcs)
    assert problem.solve(dt=1.0).converged
    problem.commit()
    F = force_on(problem, top_f, 1)
    assert F > 0 and problem.reaction(top_f, 1) == pytest.approx(-F, rel=1e-12)
    assert force_on(problem, facets["base"], 1) == pytest.approx(F, rel=1e-9)


def test_a_pinned_corner_leaves_uniaxial_stress_homogeneous():
    """Smooth base (uy = 0), a pressure p on the whole top: without more the block may slide
    in x (refused); with the corner (0, 0) pinned in x by `dirichlet_at` the elastic
    plane-strain state σyy = −p, σxx = 0 is homogeneous, the node at (0, 0) stays and the one
    at (W, 0) moves by W εxx, εxx = ν(1 + ν) p / E."""
    sample, facets = _block()
    mesh, E, nu, p = sample.mesh, 10e6, 0.3, 20e3
    V = displacement_space(mesh)
    law = MisesLaw(E=E, nu=nu, sigma_y=1e9)
    base, _ = dirichlet_on(V, facets["base"], component=1)
    _, load = pressure_on(mesh, boundary_facets(mesh, lambda x: np.isclose(x[1], H)), p)
    with pytest.raises(ParameterError, match="rigid"):
        PlasticityProblem(V, law, [base], [load])
    pin, _ = dirichlet_at(V, (0.0, 0.0), component=0)
    problem = PlasticityProblem(V, law, [base, pin], [load])
    assert problem.solve(dt=1.0).converged
    problem.commit()
    nodes = V.tabulate_dof_coordinates()[:, :2]
    u = problem.u.x.array.reshape(-1, 2)[:len(nodes)]
    ux = {x0: u[np.isclose(nodes[:, 0], x0) & np.isclose(nodes[:, 1], 0.0), 0] for x0 in (0, W)}
    ux = {x0: np.concatenate(mesh.comm.allgather(v)) for x0, v in ux.items()}
    assert len(ux[0]) and np.all(ux[0] == 0.0)
    assert len(ux[W]) and np.allclose(ux[W], W * nu * (1 + nu) * p / E, rtol=1e-10, atol=0)


def test_bad_input_is_refused_by_name():
    sample, facets = _block()
    mesh = sample.mesh
    V = displacement_space(mesh)
    with pytest.raises(ParameterError, match="^marker = 3 is not allowed; expected a function"):
        boundary_facets(mesh, 3)
    with pytest.raises(ParameterError, match="one bool per point"):
        boundary_facets(mesh, lambda x: x[0])
    with pytest.raises(ParameterError, match="marks no boundary facet .*np.isclose"):
        boundary_facets(mesh, lambda x: x[1] == 0.1234)
    with pytest.raises(ParameterError, match=r"^facets = \[-1\] is not allowed .*local facet"):
        dirichlet_on(V, np.array([-1]))
    with pytest.raises(ParameterError, match=r"^component = 2 is not allowed; expected 0 \(x\)"):
        dirichlet_on(V, facets["base"], component=2)
    with pytest.raises(ParameterError, match="^value = \\[1.0, 2.0, 3.0\\] is not allowed"):
        dirichlet_on(V, facets["base"], [1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"^point = \(0.1234, 0.0\) is not a boundary vertex"):
        dirichlet_at(V, (0.1234, 0.0))
    with pytest.raises(ParameterError, match="^point = 0.0 is not allowed; expected two finite"):
        dirichlet_at(V, 0.0)
    with pytest.raises(ParameterError, match="^traction = 5.0 is not allowed; expected 2 finite"):
        traction_on(mesh, facets["pad"], 5.0)
    with pytest.raises(ParameterError, match="^pressure = nan is not allowed"):
        pressure_on(mesh, facets["pad"], float("nan"))
    pressure_on(mesh, facets["pad"], 1.0)
    pressure_on(mesh, facets["pad"], 2.0)                 # the same part again: its tag is reused
    top = boundary_facets(mesh, lambda x: np.isclose(x[1], H))
    with pytest.raises(ParameterError, match="overlap a part that is loaded already"):
        pressure_on(mesh, top, 1.0)
    problem = _problem(sample, facets, [])
    with pytest.raises(ParameterError, match="not ±y: the force into the body along y is not"):
        force_on(problem, facets["walls"], 1)


def test_loads_on_your_own_tags_mix_with_the_helpers_and_overlaps_add():
    """A traction on the sample's own TOP tag (ufl.Measure on sample.facet_tags) and a pressure
    on a pad inside it: the problem merges the two taggings, and the pad carries both loads."""
    import ufl

    from fenics_granular import TOP

    sample, facets = _block()
    ds = ufl.Measure("ds", domain=sample.mesh, subdomain_data=sample.facet_tags)
    _, pad = pressure_on(sample.mesh, facets["pad"], 20e3)
    top = (ufl.as_vector((0.0, -3e3)), ds(TOP))                  # 3 kPa down on the whole top
    problem = _problem(sample, facets, [pad, top, *lateral_pressure(sample, 0.0)[1]])
    assert problem.solve(dt=1.0).converged
    problem.commit()
    assert force_on(problem, facets["base"], 1) == pytest.approx(20e3 * B + 3e3 * W, rel=1e-9)
