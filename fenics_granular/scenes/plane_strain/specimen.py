"""The plane-strain sample as a finite-element problem (imports dolfinx through `fem`, lazily).

Boundary conditions (stage 2, paper §4.2): bottom platen uy = 0, top platen uy prescribed
(displacement control), smooth platens by default (ux free, one corner pinned in x) or rough
(ux = 0 on both); lateral faces carry the held traction σr.  The initial stress (stage 1) is
the uniform consolidated state, which is in equilibrium with those tractions.  A weak disc
(the setup's `weak` material) seeds the band.
"""
from __future__ import annotations


class Specimen:
    """Mesh, displacement space, platens and the `PlasticityProblem` of one `PlaneStrainSetup`,
    with the owned cells' centroids [m] and areas [m²] that the measures use.

    A specimen is the scene's whole test piece — its `sample` (a `fem.mesh.TaggedMesh`: the
    generic mesh and its tags), the weak disc, the platens, the lateral pressure and the
    problem on them — so the two words name two things.  The problem warns of misspelled
    PETSc options (``check_options=True``), as the command line always has."""

    def __init__(self, setup, comm, petsc_options=None):
        from dolfinx.mesh import compute_midpoints

        from ...fem import (Disc, PlasticityProblem, cells_in_disc, displacement_space,
                            lateral_pressure, platen_bcs, rectangle_sample)

        self.setup, self.comm = setup, comm
        refine = Disc(setup.disc_center, setup.disc_radius,
                      setup.refine_h) if setup.refine_h > 0 else None
        if setup.mesh_file:                       # a committed mesh ([sample] mesh_file)
            from ...fem import msh_sample
            from .setup import check_mesh_extent

            self.sample = msh_sample(setup.mesh_file, comm)
            check_mesh_extent(setup, self.sample.width, self.sample.height)
        else:
            self.sample = rectangle_sample(setup.width, setup.height, setup.h, refine=refine,
                                           comm=comm, algorithm=setup.mesh_algorithm)
        mesh = self.sample.mesh
        self.V = displacement_space(mesh, setup.degree)
        self.platens = platen_bcs(self.V, self.sample, rough=setup.rough)
        _, tractions = lateral_pressure(self.sample, -setup.sigma_r)
        mat, weak = setup.solved_laws()
        zones = []
        if weak is not None:
            zones = [(cells_in_disc(mesh, setup.disc_center, setup.disc_radius), weak)]
        options = {**setup.solver.get("petsc_options", {}), **(petsc_options or {})}
        self.problem = PlasticityProblem(self.V, mat, self.platens.bcs, tractions,
                                         initial_stress=setup.initial_stress, zones=zones,
                                         petsc_options=options, check_options=True,
                                         linear_solver=setup.solver.get("linear_solver"))
        rule = self.problem.rule
        self.rule = rule
        self.centroids = compute_midpoints(mesh, 2, rule.cells)[:, :2]
        self.areas = rule.volumes.reshape(rule.n_cells, rule.n_points).sum(axis=1)
        self.area = comm.allreduce(float(self.areas.sum()))
        K, G = mat.K, mat.G
        self.elastic_det = (K + 4.0 * G / 3.0) * G      # det of the elastic acoustic tensor [Pa²]
        self.dofs = self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs

    def axial_strain(self):
        """Global compressive axial strain −u_top/height of the committed step."""
        return -float(self.platens.top.value) / self.setup.height
