"""What `PlasticityProblem` refuses before a step is taken, each by name: a mesh that is not
plane, a space that is not a 2-vector one, loads that are not UFL 2-vectors, and an initial
stress that is not finite or lies outside the yield surface (checked against the law itself:
the cone's surface q + μp = 0 is accepted to round-off, 10⁻³ beyond it is not)."""
import numpy as np
import pytest
import ufl
from mpi4py import MPI

import dolfinx.fem
import dolfinx.mesh

from fenics_granular.errors import ParameterError
from fenics_granular.fem import PlasticityProblem, compat, displacement_space, lateral_pressure, platen_bcs
from fenics_granular.fem.mesh import rectangle_sample

from compression import SIGMA_A, SIGMA_R, sand

pytestmark = pytest.mark.dolfinx
S0 = [SIGMA_R, SIGMA_A, SIGMA_R, 0.0]


@pytest.fixture(scope="module")
def setup():
    sample = rectangle_sample(0.08, 0.14, h=40e-3, algorithm="delaunay")
    V = displacement_space(sample.mesh)
    platens = platen_bcs(V, sample)
    _, tractions = lateral_pressure(sample, -SIGMA_R)
    return sample, V, platens.bcs, tractions


def on_cone(mat, a=-1e5):
    """[a, b, a, 0] on the cone at the start (εs = 0, ε̇s = 0): q = a − b = −μ(2a + b)/3."""
    mu = float(mat.beta_law(0.0)[0]) + float(mat.mu_bar_law(0.0)[0])
    return np.array([a, a * (3 + 2 * mu) / (3 - mu), a, 0.0])


def test_a_3d_mesh_is_refused():
    mesh = dolfinx.mesh.create_unit_cube(MPI.COMM_WORLD, 1, 1, 1)
    with pytest.raises(ParameterError, match=r"^mesh \(geometry, topology\) dimension = \(3, 3\) is not allowed; "
                                             r"expected \(2, 2\): the plugin solves plane strain"):
        PlasticityProblem(displacement_space(mesh), sand(), initial_stress=S0)


def test_a_scalar_space_is_refused():
    mesh = dolfinx.mesh.create_unit_square(MPI.COMM_WORLD, 1, 1)
    with pytest.raises(ParameterError, match=r"^V value shape = \(\) is not allowed; expected \(2,\)"):
        PlasticityProblem(compat.lagrange_space(mesh, 2), sand(), initial_stress=S0)


@pytest.mark.parametrize("bad", ["float", "no measure", "3-vector"])
def test_a_traction_that_is_not_a_2_vector_pair_is_refused(setup, bad):
    sample, V, bcs, tractions = setup
    t, ds = tractions[0]
    item = {"float": (1e5, ds), "no measure": (t,), "3-vector": (ufl.as_vector([1.0, 0.0, 0.0]), ds)}[bad]
    with pytest.raises(ParameterError, match=r"^tractions\[1\] = .* is not allowed; expected a \(traction, measure\) pair"):
        PlasticityProblem(V, sand(), bcs, [tractions[0], item], initial_stress=S0)


def test_a_scalar_body_force_is_refused(setup):
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=r"^body_force = .* is not allowed; expected a UFL 2-vector"):
        PlasticityProblem(V, sand(), bcs, tractions, body_force=-9.81 * 2000.0, initial_stress=S0)


def test_a_non_finite_initial_stress_is_refused(setup):
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=r"^initial_stress = \[-105000.0, nan, .* is not allowed; expected finite rows"):
        PlasticityProblem(V, sand(), bcs, tractions, initial_stress=lambda x: np.where(
            x[:, 1:2] > 0.1, [SIGMA_R, np.nan, SIGMA_R, 0.0], S0))


def test_tension_is_outside_a_cohesionless_cone(setup):
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=r"^initial_stress = \[10000, 10000, 10000, 0\] Pa at x = .* is not "
                                             r"allowed: it is outside the elastic domain of its law \(a zero-strain "
                                             r"step returns it to \[0, 0, 0, 0\] Pa; (\d+) of \1 Gauss points"):
        PlasticityProblem(V, sand(), bcs, tractions, initial_stress=[1e4, 1e4, 1e4, 0.0])


@pytest.mark.parametrize("model", ["rate-dependent", "no-dilatancy"])
def test_the_yield_surface_is_the_limit(setup, model):
    """On the cone (to round-off) is accepted; 10⁻³ beyond it, only where x > 40 mm, is refused,
    with the count of those points."""
    sample, V, bcs, tractions = setup
    mat = sand(model)
    s = on_cone(mat)
    problem = PlasticityProblem(V, mat, bcs, tractions, initial_stress=s)
    assert np.abs(problem.committed.stress - s).max() <= 1e-9 * 1e5
    beyond = s + [0.0, 1e-3 * (s[1] - s[0]), 0.0, 0.0]            # q up by 10⁻³ at fixed xx, zz
    right = problem.rule.coordinates[:, 0] > 0.04
    n_right = MPI.COMM_WORLD.allreduce(int(right.sum()))
    assert 0 < n_right < MPI.COMM_WORLD.allreduce(len(right))
    with pytest.raises(ParameterError, match=rf"outside the elastic domain of its law .*; {n_right} of \d+ Gauss points"):
        PlasticityProblem(V, mat, bcs, tractions, initial_stress=lambda x: np.where(x[:, :1] > 0.04, beyond, s))


@pytest.mark.mpi
def test_a_bad_initial_stress_on_one_rank_is_refused_on_all():
    """mpirun -n 2: the bad rows sit on the last rank only; both ranks raise, nobody hangs."""
    from mpi_run import mpirun

    proc = mpirun(2, "parallel_inputs.py")
    lines = sorted(line.split(" ", 2) for line in proc.stdout.splitlines() if line[:2] in ("0 ", "1 "))
    assert [(r, c) for r, c, _ in lines] == [(r, c) for r in "01" for c in ("nan", "shape", "tension")]
    assert all(rest.startswith("refused: initial_stress") for *_, rest in lines), lines
    tension = [rest for _, c, rest in lines if c == "tension"]
    assert tension[0] == tension[1] and "returns it to [0, 0, 0, 0] Pa" in tension[0]


def test_a_list_pair_and_a_sum_of_measures_are_tractions_too(setup):
    """[t, ds] and (t, ds(1) + ds(2)) are what UFL accepts, so the problem accepts them; the
    sum loads both sides once, like the two pairs."""
    sample, V, bcs, tractions = setup
    (t_left, ds_left), (t_right, ds_right) = tractions
    pairs = PlasticityProblem(V, sand(), bcs, tractions, initial_stress=S0)
    listed = PlasticityProblem(V, sand(), bcs, [list(p) for p in tractions], initial_stress=S0)
    summed = PlasticityProblem(V, sand(), bcs, [(t_left, ds_left + ds_right)], initial_stress=S0)  # both −p n
    f = pairs.loads.now()[1].norm()
    assert f > 0
    for p in (listed, summed):
        assert p.loads.now()[1].norm() == pytest.approx(f, rel=1e-12)


@pytest.mark.parametrize("cells, shown", [([10 ** 6], r"\[1000000\]"), ([0, -1], r"\[-1\]"), ([0.5], r"\[0.5\]")])
def test_zone_cells_must_be_local_cell_indices(setup, cells, shown):
    """−1 would pick the last cell (numpy), 0.5 cell 0, 10⁶ nothing: all three silently before."""
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=rf"^zones\[0\] cells = {shown} is not allowed; expected integer local "
                                             r"cell indices in \[0, \d+\)"):
        PlasticityProblem(V, sand(), bcs, tractions, initial_stress=S0, zones=[(np.array(cells), sand())])


def test_one_dirichlet_condition_alone_is_a_list_of_one(setup):
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=r"^bcs = 1 Dirichlet condition\(s\) is not allowed: they leave a rigid"):
        PlasticityProblem(V, sand(), bcs[0], tractions, initial_stress=S0)
    with pytest.raises(ParameterError, match=r"^bcs\[1\] = 'top' is not allowed; expected a dolfinx DirichletBC"):
        PlasticityProblem(V, sand(), [bcs[0], "top"], tractions, initial_stress=S0)


def test_solver_settings_are_named(setup):
    sample, V, bcs, tractions = setup
    with pytest.raises(ParameterError, match=r"^petsc_options = .*'snes_linesearch_type': 'foo'.* is not allowed: "
                                             r"PETSc refused them"):
        PlasticityProblem(V, sand(), bcs, tractions, initial_stress=S0, petsc_options={"snes_linesearch_type": "foo"})
    for degree in (0, -2, 1.5):
        with pytest.raises(ParameterError, match=rf"^quadrature_degree = {degree} is not allowed"):
            PlasticityProblem(V, sand(), bcs, tractions, initial_stress=S0, quadrature_degree=degree)


@pytest.mark.parametrize("component", [2, -1])
def test_a_reaction_component_is_x_or_y(setup, component):
    """−1 crashed the process (SEGV inside locate_dofs_topological)."""
    sample, V, bcs, tractions = setup
    problem = PlasticityProblem(V, sand(), bcs, tractions, initial_stress=S0)
    with pytest.raises(ParameterError, match=rf"^component = {component} is not allowed; expected 0 \(x\) or 1 \(y\)"):
        problem.reaction(sample.facet_tags.find(1), component)


def test_linear_triangles_warn_of_locking(setup):
    sample, V, bcs, tractions = setup
    from fenics_granular.errors import LockingWarning
    from fenics_granular.fem import platen_bcs

    V1 = displacement_space(sample.mesh, 1)
    with pytest.warns(LockingWarning, match=r"^V of degree 1 on triangles locks under plastic flow"):
        PlasticityProblem(V1, sand(), platen_bcs(V1, sample).bcs, tractions, initial_stress=S0)
