"""Patch test: homogeneous plane-strain compression of the 80 × 140 mm sample (smooth platens,
constant lateral stress, no imperfection) equals the material-point driver to 1e-8 relative over
the whole history, through peak and softening, for the three models.

The rate-independent history stops at 5 % axial strain: later in the softening branch the
homogeneous solution of the discrete problem is unstable (a bifurcation, the onset of
localization), and round-off grows about fivefold per step — measured: 1e-13 at 5 %, 1e-9 at
5.6 %, 4e-6 at 6 %.  The rate term regularizes the other two models, which stay at 1e-13.
"""
import numpy as np
import pytest

from fenics_granular.fem import RIGHT
from fenics_granular.material import driver
from fenics_granular.material.tensors import p_q

from compression import SIGMA_A, SIGMA_R, build, run, sand

HISTORY = {"rate-dependent": (0.06, 60), "rate-independent": (0.05, 50), "no-dilatancy": (0.06, 60)}


@pytest.mark.dolfinx
@pytest.mark.parametrize("model,quads", [("rate-dependent", False), ("rate-independent", False),
                                         ("no-dilatancy", False), ("rate-dependent", True)])
def test_homogeneous_compression_matches_driver(model, quads):
    mat = sand(model)
    AXIAL, STEPS = HISTORY[model]
    ref = driver.plane_strain(mat.law, sigma_lateral=SIGMA_R, sigma_axial0=SIGMA_A,
                              axial_rate=AXIAL, axial_strain=AXIAL, n_steps=STEPS)
    sample, problem, platens = build(mat, quads=quads)
    right = sample.facet_tags.find(RIGHT)
    axial, lateral, fields, strains = [], [], [], []

    def record(k, res):
        axial.append(problem.reaction(platens.top_facets, 1) / sample.width)
        lateral.append(problem.reaction(right, 0) / sample.height)
        strains.append(problem.current.strain.copy())
        fields.append(problem.state.stress.copy())

    run(sample, problem, platens, AXIAL, STEPS, record)
    stress = np.array(fields)                           # (steps, N, 4)
    scale = np.abs(ref["stress"]).max()
    # every Gauss point carries the driver's stress (all four components)
    assert np.abs(stress - ref["stress"][:, None, :]).max() <= 1e-8 * scale
    # the platen reaction gives the global axial stress, the lateral face the confinement
    assert np.abs(np.array(axial) - ref["stress"][:, 1]).max() <= 1e-8 * scale
    # on the loaded lateral face internal and applied forces balance (residual = 0 there)
    assert np.abs(np.array(lateral)).max() <= 1e-8 * scale
    # and the whole strain history (lateral expansion included) is the driver's
    strain = np.array(strains)
    assert np.abs(strain - ref["strain"][:, None, :]).max() <= 1e-8 * np.abs(ref["strain"]).max()
    for name in ("eps_s", "eps_v", "mu_bar", "beta"):
        got = getattr(problem.current, name)
        assert np.abs(got - ref[name][-1]).max() <= 1e-8 * max(np.abs(ref[name]).max(), 1e-12), name
    # the path goes through a peak of q/|p| and softens after it (not for the fluid model)
    p, q = p_q(ref["stress"])
    ratio = -q / p
    if model != "no-dilatancy":
        peak = int(np.argmax(ratio))
        assert 0 < peak < STEPS - 10 and ratio[-1] < ratio[peak] - 0.05


@pytest.mark.dolfinx
def test_elastic_step_smooth_closed_form_rough_stiffer():
    """Smooth platens, constant lateral stress: Δσyy = E/(1 − ν²) Δεyy exactly; rough platens
    restrain the lateral expansion at the ends and carry more."""
    mat = sand()
    d_eps = 1e-4                                        # elastic: far below yield
    stresses = []
    for rough in (False, True):
        sample, problem, platens = build(mat, h=10e-3, rough=rough)
        platens.top.value = -d_eps * sample.height
        res = problem.solve(1.0)
        assert res.converged and (problem.current.regime == 0).all()
        problem.commit()
        stresses.append(problem.reaction(platens.top_facets, 1) / sample.width)
    smooth, rough = stresses
    expect = SIGMA_A - mat.E / (1 - mat.nu ** 2) * d_eps
    assert abs(smooth - expect) <= 1e-10 * abs(expect)
    assert rough < smooth - 1e-3 * (expect - SIGMA_A)


@pytest.mark.dolfinx
@pytest.mark.parametrize("model", ["rate-dependent", "rate-independent"])
def test_unloading_and_reloading_match_the_driver(model):
    """A user's own loop that reverses the platen: load to 2 %, unload 0.5 %, reload to 3 % in
    equal steps at a fixed dt.  Every step equals the material-point driver on the same axial
    strain path; the unloading is elastic (no point flows, Δσyy = E/(1 − ν²) Δεyy exactly), and
    the reloading flows again before it regains the unloading point's stress in the rate-dependent
    model (μ̄ falls back to μ̄l while the flow stops), at it in the rate-independent one."""
    mat = sand(model)
    d, dt = 1e-3, 0.05
    path = [k * d for k in range(1, 21)] + [0.02 - k * d for k in range(1, 6)] \
        + [0.015 + k * d for k in range(1, 16)]
    sample, problem, platens = build(mat)
    axial, regimes = [], []
    for eps in path:
        platens.top.value = -eps * sample.height
        res = problem.solve(dt)
        assert res.converged, (eps, res.reason_name)
        problem.commit()
        axial.append(problem.reaction(platens.top_facets, 1) / sample.width)
        regimes.append(problem.current.regime.copy())
    state = mat.law.initial_state(1, 4, stress=np.array([SIGMA_R, SIGMA_A, SIGMA_R, 0.0]))
    updates, _ = driver.mixed_control(mat.law, state, np.zeros(4), [-e for e in path], dt, [0], [SIGMA_R])
    ref = np.array([u.stress[0][1] for u in updates])
    assert np.abs(np.array(axial) - ref).max() <= 1e-8 * np.abs(ref).max()
    unload = slice(20, 25)
    assert all((r == 0).all() for r in regimes[unload]) and (regimes[19] != 0).all()
    slope = np.diff(axial[19:25]) / d                   # stress change per unit unloading strain
    assert np.allclose(slope, mat.E / (1 - mat.nu ** 2), rtol=1e-9)
    back = 29                                           # the reloading step back at 2 %
    assert path[back] == pytest.approx(path[19], rel=1e-12)
    first_flow = next(k for k in range(25, len(path)) if (regimes[k] != 0).all())
    if model == "rate-dependent":
        assert first_flow <= back and abs(axial[back]) < (1 - 1e-3) * abs(axial[19])   # −0.35 %
    else:                    # the yield surface is met at the end of that step (up to round-off)
        assert first_flow in (back, back + 1) and axial[back] == pytest.approx(axial[19], rel=1e-8)


@pytest.mark.dolfinx
@pytest.mark.parametrize("model", ["rate-dependent", "rate-independent"])
def test_simple_shear_matches_the_law_at_a_point(model):
    """Simple shear u = (γ y, 0) on the whole boundary of a sample at p0 = −100 kPa, through
    yield (γ ≈ 0.4 %) to γ = 2 %: every Gauss point carries the law's own response to the strain
    [0, 0, 0, √2 γ/2], step by step (the dilatant flow is held by the boundary, so p grows).
    The compression tests have no shear strain: this one fails for a wrong shear factor in the
    strain, the stress or the tangent's shear rows."""
    import dolfinx.fem
    from dolfinx.mesh import exterior_facet_indices

    from fenics_granular.fem import PlasticityProblem, displacement_space, rectangle_sample

    mat, p0, steps = sand(model), -100e3, 20
    sample = rectangle_sample(0.08, 0.14, h=20e-3, algorithm="frontal-delaunay")
    mesh = sample.mesh
    V = displacement_space(mesh)
    mesh.topology.create_connectivity(1, 2)
    dofs = dolfinx.fem.locate_dofs_topological(V, 1, exterior_facet_indices(mesh.topology))
    g = dolfinx.fem.Function(V)
    problem = PlasticityProblem(V, mat, [dolfinx.fem.dirichletbc(g, dofs)], initial_stress=[p0, p0, p0, 0.0])
    state = mat.law.initial_state(1, 4, [p0, p0, p0, 0.0])
    regimes = set()
    for k in range(1, steps + 1):
        gamma = 0.02 * k / steps
        g.interpolate(lambda x: np.vstack([gamma * x[1], 0.0 * x[0]]))
        res = problem.solve(1.0 / steps)
        assert res.converged, (k, res.reason_name)
        problem.commit()
        ref = mat.law.evaluate(np.array([[0.0, 0.0, 0.0, np.sqrt(2.0) * gamma / 2]]), state, 1.0 / steps)
        state.commit(ref)
        got = problem.state.stress
        assert np.abs(got - ref.stress).max() <= 1e-8 * np.abs(ref.stress).max(), k
        assert np.abs(problem.state.eps_s - ref.eps_s).max() <= 1e-8 * max(ref.eps_s.max(), 1e-12), k
        regimes.add(int(ref.regime[0]))
    assert regimes == {0, 1} and ref.stress[0, 0] < 1.2 * p0      # elastic, then flowing; p rises
