"""The plane-strain sample as a finite-element problem (imports dolfinx through `fem`).

Boundary conditions (stage 2, paper §4.2): bottom platen uy = 0, top platen uy prescribed
(displacement control), smooth platens by default (ux free, one corner pinned in x) or rough
(ux = 0 on both); lateral faces carry the held traction σr.  The initial stress (stage 1) is
the uniform consolidated state, which is in equilibrium with those tractions.

Loading (`loading` dict, JSON-able for checkpoints): "axial" mode prescribes the top
displacement −εa(t − t_shift)·height; "lateral" mode (taken over by the scene when a step will
not converge under axial control: a snap-back) prescribes the mean lateral expansion
c0 + rate·(t − t0) instead and solves for the top displacement (`fem.control`), until the
platen is one nominal step's travel past the deepest position it had reached; then axial
control resumes at the nominal rate, shifted in time by t_shift.

Global measures: the axial stress σa is the top-platen reaction over the width; σr is the
applied lateral stress; σzz the sample average of the out-of-plane stress.  From these,
``sigma1_sigma3`` = σa/σr and ``stress_ratio`` = −q/p of the average stress (q = √(3 J2)).
"""
from __future__ import annotations

import numpy as np

from ..analysis import band as band_analysis
from ..analysis.acoustic import localization
from ..material.return_map import CONE
from ..material.tensors import elastic_matrix


class PlaneStrainModel:
    """Mesh, spaces, boundary conditions and the `PlasticityProblem` of one setup."""

    def __init__(self, setup, comm, petsc_options=None):
        from dolfinx.mesh import compute_midpoints

        from ..fem import (Disc, PlasticityProblem, cells_in_disc, displacement_space, lateral_pressure,
                           platen_bcs, rectangle_sample)

        self.setup, self.comm = setup, comm
        refine = Disc(setup.disc_center, setup.disc_radius, setup.refine_h) if setup.refine_h > 0 else None
        self.sample = rectangle_sample(setup.width, setup.height, setup.h, refine=refine, comm=comm,
                                       algorithm=setup.mesh_algorithm)
        mesh = self.sample.mesh
        self.V = displacement_space(mesh, setup.degree)
        self.platens = platen_bcs(self.V, self.sample, rough=setup.rough)
        _, tractions = lateral_pressure(self.sample, -setup.sigma_r)
        mat, weak = setup.solved_materials()
        zones = []
        if weak is not None:
            zones = [(cells_in_disc(mesh, setup.disc_center, setup.disc_radius), weak)]
        options = {**setup.solver.get("petsc_options", {}), **(petsc_options or {})}
        self.problem = PlasticityProblem(self.V, mat, self.platens.bcs, tractions,
                                         initial_stress=setup.initial_stress, zones=zones,
                                         petsc_options=options)
        rule = self.problem.rule
        self.rule = rule
        self.centroids = compute_midpoints(mesh, 2, rule.cells)[:, :2]
        self.areas = rule.volumes.reshape(rule.n_cells, rule.n_points).sum(axis=1)
        self.area = comm.allreduce(float(self.areas.sum()))
        K, G = mat.K, mat.G
        self.elastic_det = (K + 4.0 * G / 3.0) * G
        self.dofs = self.V.dofmap.index_map.size_global * self.V.dofmap.index_map_bs
        self.lateral = self._lateral_control()
        self.loading = {"mode": "axial", "t_shift": 0.0}
        self._widening = (0.0, 0.0)           # committed l·u before and after the last step

    def _lateral_control(self):
        import ufl

        from ..fem import LEFT, RIGHT
        from ..fem.control import IndirectControl

        v = ufl.TestFunction(self.V)
        ds = ufl.Measure("ds", domain=self.sample.mesh, subdomain_data=self.sample.facet_tags)
        H = self.setup.height
        return IndirectControl(self.problem, self.platens.top, v[0] / H * ds(RIGHT) - v[0] / H * ds(LEFT))

    # -- stepping ------------------------------------------------------------------------
    def solve(self, t, dt):
        ld = self.loading
        if ld["mode"] == "axial":
            self.platens.top.value = self.setup.top_displacement(t - ld["t_shift"])
            r = self.problem.solve(dt)
        else:
            self.lateral.target = ld["c0"] + ld["rate"] * (t - ld["t0"])
            r = self.problem.solve(dt, control=self.lateral)
        return r.converged, r.iterations, r.residual_norms, r.reason_name

    def accept(self):
        self.problem.commit()
        self.lateral.commit()
        self._widening = (self._widening[1], self.lateral.value())

    def reject(self):
        self.problem.reject()
        self.lateral.reject()

    @property
    def last_dt(self):
        """Length of the last committed step."""
        return self.problem.last_dt

    def axial_strain(self):
        """Global compressive axial strain −u_top/height of the committed step."""
        return -float(self.platens.top.value) / self.setup.height

    def switch_to_lateral(self, t):
        """Lateral control from time t on, at the lateral expansion rate of the last step;
        False when that rate is not positive (nothing to follow)."""
        before, now = self._widening
        rate = (now - before) / self.last_dt
        if not rate > 0:
            return False
        self.loading = {"mode": "lateral", "c0": now, "t0": t, "rate": rate, "t_shift": self.loading["t_shift"],
                        "deepest": self.axial_strain()}
        return True

    def resume_axial(self, t):
        """Back to axial control once the platen is a nominal step's travel past its deepest
        position (True if so): the turning points of the snap-back are behind."""
        ld, setup = self.loading, self.setup
        margin = setup.axial_strain_end / setup.steps
        if ld["mode"] != "lateral" or self.axial_strain() <= ld["deepest"] + margin:
            return False
        self.loading = {"mode": "axial", "t_shift": t - self.axial_strain() / self.setup.axial_rate}
        return True

    def end_time(self):
        """When the test ends, in the current loading mode (no end under lateral control)."""
        if self.loading["mode"] == "lateral":
            return np.inf
        return self.setup.total_time + self.loading["t_shift"]

    def finished(self, t):
        """At the end time, or (under lateral control) at the final axial strain."""
        return (t >= self.end_time() * (1 - 1e-12)
                or self.axial_strain() >= self.setup.axial_strain_end * (1 - 1e-12))

    # -- measures ------------------------------------------------------------------------
    def global_stress(self):
        """Sample-level stresses [Pa] and ratios (see module docstring)."""
        sa = self.problem.reaction(self.platens.top_facets, 1) / self.setup.width
        sr = self.setup.sigma_r
        szz = self.rule.integrate(self.problem.current.stress[:, 2]) / self.area
        p = (sa + sr + szz) / 3.0
        q = np.sqrt(0.5 * ((sa - sr) ** 2 + (sr - szz) ** 2 + (szz - sa) ** 2))
        return {"axial_stress": sa, "lateral_stress": sr, "out_of_plane_stress": szz,
                "stress_ratio": -q / p, "sigma1_sigma3": sa / sr}

    def cell_fields(self):
        """Owned-cell averages of the committed point fields (n_cells,) each."""
        fields = self.problem.point_fields(self.problem.current)
        return {k: self.rule.cell_average(v) for k, v in fields.items() if k != "regime"}

    def band(self, fields=None):
        """`analysis.band.BandReport` of the committed step, identical on every rank."""
        f = fields or self.cell_fields()
        xy, area, rate, mu_bar, beta = band_analysis.gather_cells(
            self.comm, self.centroids, self.areas, f["rate"], f["mu_bar"], f["beta"])
        return band_analysis.analyse(xy, area, rate, mu_bar, beta, self.setup.h, k=self.setup.band["k"])

    def incipient(self, fields, acoustic):
        """`analysis.band.incipient_rays` around the weak disc's centre (without a disc: the point
        of first loss of ellipticity of the `acoustic` dict), identical on every rank.  The
        annulus runs from one cell beyond the disc (at least 3 mm) to [band] onset_radius_mm, at
        least 8 cells."""
        s = self.setup
        nucleus = s.disc_center if s.weak is not None else acoustic["point_m"]
        xy, area, rate = band_analysis.gather_cells(self.comm, self.centroids, self.areas, fields["rate"])
        inner = (s.disc_radius if s.weak is not None else 0.0) + max(s.h, 3e-3)
        outer = max(1e-3 * s.band["onset_radius_mm"], 8.0 * s.h, 2.0 * inner)
        return band_analysis.incipient_rays(xy, area, rate, nucleus, inner, outer, s.h)

    def in_out_means(self, fields, name):
        """Area-weighted means of cell field `name` inside and outside the band (`band_cells`)."""
        mask, a, f = self.band_cells(fields["rate"]), self.areas, fields[name]
        s = self.comm.allreduce(np.array([a[mask] @ f[mask], a[mask].sum(), a[~mask] @ f[~mask], a[~mask].sum()]))
        return s[0] / s[1] if s[1] > 0 else float("nan"), s[2] / s[3] if s[3] > 0 else float("nan")

    def band_cells(self, rate):
        """Local mask of the in-band owned cells (the criterion of `analysis.band.in_band`,
        with the area-weighted mean rate reduced over all ranks)."""
        total = self.comm.allreduce(float(np.dot(self.areas, rate)))
        return rate > self.setup.band["k"] * total / self.area

    def acoustic(self, cell_mask=None):
        """Loss of ellipticity over the cone Gauss points (same result on every rank).

        det_min: min of det A / det A_elastic over all points, with the conjugate inclinations
        [deg from the horizontal] and position [m] of the minimising point (ties broken by
        position).  right_deg / left_deg: medians, over the cone points of the cells in
        `cell_mask` (the band), of the minimising conjugate leaning right (inclination < 90°)
        and left (> 90°) — the direction of det A's minimum does not depend on the hardening,
        so it is the Rudnicki–Rice angle of that material whether det has crossed 0 or not;
        n_points: how many band points entered."""
        upd = self.problem.current
        cone = np.flatnonzero(upd.regime == CONE)
        best = (np.inf, (np.nan, np.nan), (np.nan, np.nan))
        sel = np.zeros((0, 2))
        if len(cone):
            loc = localization(upd.tangent[cone], scale=self.elastic_det, resolution_deg=1.0)
            i = int(np.argmin(loc["det_min"]))
            best = (float(loc["det_min"][i]), tuple(float(a) for a in loc["inclination_deg"][i]),
                    tuple(float(c) for c in self.rule.coordinates[cone[i]]))
            if cell_mask is not None:
                sel = loc["inclination_deg"][cell_mask[self.rule.point_cells[cone]]]
        det, incl, xy = min(self.comm.allgather(best), key=lambda b: (b[0], b[2]))
        sel = np.concatenate(self.comm.allgather(sel)).ravel()
        sel = sel[np.isfinite(sel)]
        right, left = sel[sel < 90.0], sel[sel >= 90.0]
        return {"det_min": det, "inclinations_deg": incl, "point_m": xy, "n_points": int(len(sel) // 2),
                "right_deg": float(np.median(right)) if len(right) else None,
                "left_deg": float(np.median(left)) if len(left) else None}

    # -- checkpoint ----------------------------------------------------------------------
    def arrays(self):
        """The committed step of this rank (`PlasticityProblem.checkpoint`)."""
        return self.problem.checkpoint()

    def meta(self):
        """The loading state for the checkpoint's JSON."""
        return {"loading": self.loading, "lateral": self.lateral.as_dict(), "widening": list(self._widening)}

    def restore(self, arrays, meta=None):
        self.problem.restore(arrays)
        if meta and "loading" in meta:
            self.loading, self._widening = meta["loading"], tuple(meta["widening"][:2])
            self.lateral.load(meta["lateral"])

    def frame(self, fields=None):
        """Arrays for one XDMF frame of this rank, each row with its position (so that frames
        written before a restart on another rank count still place): owned-cell fields at the
        cell midpoints, the displacement of the owned nodes."""
        f = fields or self.cell_fields()
        keep = ("eps_s", "rate", "mu_bar", "beta", "q", "p")
        n, bs = self.V.dofmap.index_map.size_local, self.V.dofmap.index_map_bs
        return {"u": self.problem.u.x.array[: n * bs].reshape(n, bs).copy(),
                "node_xy": self.V.tabulate_dof_coordinates()[:n, :2], "cell_xy": self.centroids,
                **{k: f[k] for k in keep}}

    def write_xdmf(self, folder, frames):
        """XDMF (+h5) per field over the frames [(t, arrays of all ranks joined)]: displacement
        (P1 interpolant), eps_s, shear_strain_rate, mu_bar, beta, q, p as DG0 cell averages."""
        from ..fem.checkpoint import match_rows
        from ..fem.output import FieldWriter, dg0_functions

        names = {"eps_s": "eps_s", "rate": "shear_strain_rate", "mu_bar": "mu_bar", "beta": "beta",
                 "q": "q", "p": "p"}
        mesh = self.sample.mesh
        nodes = self.V.tabulate_dof_coordinates()[:, :2]
        u_keep = self.problem.u.x.array.copy()
        with FieldWriter(folder, mesh) as w:
            for t, arr in frames:
                at_node = match_rows(arr["node_xy"], nodes, "frame nodes")
                at_cell = match_rows(arr["cell_xy"], self.centroids, "frame cells")
                self.problem.u.x.array[:] = arr["u"][at_node].reshape(-1)
                funcs = dg0_functions(mesh, {names[k]: arr[k][at_cell] for k in names})
                w.write([self.problem.u] + list(funcs.values()), t)
        self.problem.u.x.array[:] = u_keep


def gather_polygons(model, fields):
    """(polygons (n, nv, 2), {eps_s, q}) of all cells on rank 0 (None elsewhere), for contours."""
    from .plane_strain_figures import cell_polygons

    polys = cell_polygons(model.sample.mesh, model.rule.n_cells)
    parts = model.comm.gather((polys, fields["eps_s"], fields["q"]), root=0)
    if model.comm.rank != 0:
        return None, None
    return (np.concatenate([p[0] for p in parts]),
            {"eps_s": np.concatenate([p[1] for p in parts]), "q": np.concatenate([p[2] for p in parts])})
