"""gmsh samples (physical groups, sizes, quads, refinement, weak-zone cells) and output helpers."""
import h5py
import numpy as np
import pytest
import ufl

import dolfinx.fem
from fenics_granular.fem import (BOTTOM, LEFT, RIGHT, TOP, Box, Disc, cells_in_disc, compat,
                                 msh_sample, rectangle_sample)
from fenics_granular.fem.output import FieldWriter, dg0_functions
from fenics_granular.material import ParameterError

from compression import build, run, sand

pytestmark = pytest.mark.dolfinx


def _measure(sample, tag=None):
    mesh = sample.mesh
    if tag is None:
        form = dolfinx.fem.form(dolfinx.fem.Constant(mesh, 1.0) * ufl.dx(domain=mesh))
    else:
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=sample.facet_tags)
        form = dolfinx.fem.form(dolfinx.fem.Constant(mesh, 1.0) * ds(tag))
    return mesh.comm.allreduce(dolfinx.fem.assemble_scalar(form))


@pytest.mark.parametrize("quads", [False, True])
def test_sample_groups_and_size(quads):
    sample = rectangle_sample(0.08, 0.14, h=8e-3, quads=quads, algorithm="frontal-delaunay")
    assert sample.mesh.topology.cell_name() == ("quadrilateral" if quads else "triangle")
    assert abs(_measure(sample) - 0.08 * 0.14) < 1e-15
    for tag, length in ((BOTTOM, 0.08), (TOP, 0.08), (LEFT, 0.14), (RIGHT, 0.14)):
        assert abs(_measure(sample, tag) - length) < 1e-15
    x = sample.mesh.geometry.x
    assert np.allclose(x[:, :2].min(axis=0), 0) and np.allclose(x[:, :2].max(axis=0), [0.08, 0.14])
    # element count scales as h^-2 (area / h^2 times ~2 triangles or ~1 quad)
    n = compat.num_owned_cells(sample.mesh)
    assert 0.7 < n / (0.08 * 0.14 / 8e-3 ** 2 * (1 if quads else 2.3)) < 1.3


@pytest.mark.parametrize("zone", [Disc((0.0, 0.07), 0.01, 1e-3), Box(0.0, 0.02, 0.06, 0.08, 1e-3)])
def test_refinement_zone_and_weak_cells(zone):
    sample = rectangle_sample(0.08, 0.14, h=6e-3, refine=zone, algorithm="frontal-delaunay")
    mesh = sample.mesh
    nodes = mesh.geometry.x[:, :2][compat.geometry_dofs(mesh)]            # (cells, k, 2)
    h = np.linalg.norm(nodes[:, :, None] - nodes[:, None, :], axis=-1).max(axis=(1, 2))
    weak = cells_in_disc(mesh, (0.0, 0.07), 0.005, include_ghosts=False)
    mid = dolfinx.mesh.compute_midpoints(mesh, 2, weak)
    assert len(weak) > 20 and (np.hypot(mid[:, 0], mid[:, 1] - 0.07) <= 0.005).all()
    far = np.hypot(*(dolfinx.mesh.compute_midpoints(mesh, 2, np.arange(len(h), dtype=np.int32))[:, :2]
                     - [0.0, 0.07]).T) > 0.045      # beyond the transition
    assert np.median(h[weak]) < 2.5e-3 and np.median(h[far]) > 5e-3


def test_msh_script_round_trip(tmp_path):
    """meshes/rectangle.py writes what rectangle_sample builds; msh_sample reads it back."""
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "meshes" / "rectangle.py"
    spec = importlib.util.spec_from_file_location("rectangle_script", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main([str(tmp_path / "s.msh"), "--h", "10"]) == 0
    read = msh_sample(tmp_path / "s.msh")
    built = rectangle_sample(0.08, 0.14, h=10e-3)        # delaunay: the script's, the scene's
    assert compat.num_owned_cells(read.mesh) == compat.num_owned_cells(built.mesh)
    frontal = rectangle_sample(0.08, 0.14, h=10e-3, algorithm="frontal-delaunay")
    assert compat.num_owned_cells(frontal.mesh) != compat.num_owned_cells(built.mesh)
    assert (read.width, read.height) == pytest.approx((0.08, 0.14))
    for tag, length in ((TOP, 0.08), (LEFT, 0.14)):
        assert abs(_measure(read, tag) - length) < 1e-15


def test_bad_size_is_refused():
    with pytest.raises(ParameterError, match=r"^h = 0\.05 is not allowed; expected <= half the smaller side \(0\.04 m\)$"):
        rectangle_sample(0.08, 0.14, h=0.05)
    with pytest.raises(ParameterError, match=r"^width = -1\.0 is not allowed; expected > 0$"):
        rectangle_sample(width=-1.0, height=0.14, h=2e-3)


def test_cell_averages_dg0_and_xdmf(tmp_path):
    sample, problem, platens = build(sand(), h=20e-3, weak=0.8)
    run(sample, problem, platens, 0.01, 5)
    fields = problem.cell_averages()
    rule = problem.rule
    eps = problem.point_fields()["eps_s"]
    dofs = compat.cell_dofs(fields["eps_s"].function_space)[: rule.n_cells, 0]
    assert np.allclose(fields["eps_s"].x.array[dofs], rule.cell_average(eps), rtol=0, atol=1e-15)
    # the DG0 integral equals the quadrature integral (the projection is exact on cell averages)
    integral = dolfinx.fem.assemble_scalar(dolfinx.fem.form(fields["eps_s"] * ufl.dx))
    assert abs(integral - rule.integrate(eps)) <= 1e-14 * abs(integral)
    assert set(np.unique(fields["regime"].x.array)) <= {0.0, 1.0, 2.0}
    extra = dg0_functions(sample.mesh, {"ones": np.ones(rule.n_cells)})["ones"]
    with FieldWriter(tmp_path, sample.mesh) as out:
        for t in (0.0, 1.0):
            out.write([fields["eps_s"], extra, problem.u], t)
    for name in ("eps_s", "ones", "displacement"):
        assert (tmp_path / f"{name}.xdmf").exists()
    with h5py.File(tmp_path / "eps_s.h5") as h5:
        steps = list(h5["Function/eps_s"])
        assert len(steps) == 2
        data = h5["Function/eps_s"][steps[-1]][()].ravel()
    assert np.isclose(np.sort(data), np.sort(fields["eps_s"].x.array[dofs])).all()
    with h5py.File(tmp_path / "displacement.h5") as h5:
        u = h5["Function/displacement"][list(h5["Function/displacement"])[-1]][()]
    assert u.shape[1] in (2, 3) and np.isclose(u[:, 1].min(), platens.top.value)
