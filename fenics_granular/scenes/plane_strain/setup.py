"""The plane-strain scene as validated numbers (SI), read from its TOML file — no dolfinx here.

Geometry: x ∈ [0, width] lateral, y ∈ [0, height] axial, metres.  Stresses tension positive
[Pa].  Time: the scene's `time_scale` ("pseudo": the test lasts `pseudo_duration` units, in
which rate_star is given; "physical": seconds at the paper's 1.4 %/h).  `axial_strain` in outputs is the compressive global axial strain
−u_top/height (positive in compression, as the paper's εa).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...errors import ParameterError, require
from ...gmsh_algorithms import ALGORITHMS
from ...material.params import Material
from ..config import load_scene, section

SAMPLE = {"width_mm": 80.0, "height_mm": 140.0, "mesh_size_mm": 4.0, "degree": 2, "platens": "smooth",
          "mesh_algorithm": "delaunay"}
LOADING = {"sigma_a_kPa": -210.0, "sigma_r_kPa": -105.0, "sigma_zz": "sigma_r", "axial_strain": 0.085,
           "steps": 170, "time_scale": "pseudo", "pseudo_duration": 1.0, "physical_rate_per_hour": 0.014}
IMPERFECTION = {"kind": "weak-disc", "center_mm": [0.0, 70.0], "radius_mm": 6.0, "mu_l": 1.10,
                "refine_mm": 0.0}
BAND = {"k": 2.0, "localized_ratio": 20.0, "min_length_fraction": 0.5, "onset_radius_mm": 40.0}
SOLVER = {"max_cuts": 8, "snap_back": "lateral", "max_steps_factor": 10, "grow": 1.5, "easy_iterations": 6, "checkpoint_every": 1,
          "regularization_eta": 0.0025, "petsc_options": {}}
OUTPUT = {"frames": 17}
# rate (1/time) up to which the regularizing viscosity stays linear (see `regularized`)
_LINEAR_UP_TO = 1e6


@dataclass(frozen=True)
class PlaneStrainSetup:
    """Everything a plane-strain run needs; build with `from_scene`."""

    material: Material          # the physical material (scene model)
    weak: Material | None       # material of the weak disc, or None
    width: float                # m
    height: float               # m
    h: float                    # element size [m]
    degree: int
    rough: bool
    mesh_algorithm: str         # gmsh triangle algorithm (gmsh_algorithms.ALGORITHMS)
    sigma_a: float              # Pa, initial axial stress (< 0)
    sigma_r: float              # Pa, lateral stress, held (< 0)
    sigma_zz: float             # Pa, initial out-of-plane stress
    axial_strain_end: float     # final compressive axial strain
    steps: int                  # nominal steps
    time_scale: str
    total_time: float           # pseudo-time units (rate_star is per unit) or s
    disc_center: tuple          # m
    disc_radius: float          # m
    refine_h: float             # m, 0 = none
    band: dict
    solver: dict
    frames: int
    scene_path: str

    @classmethod
    def from_scene(cls, name_or_path="plane_strain", model=None, mesh_size_mm=None):
        """Read and validate a scene (a packaged name or a TOML path); `model` and `mesh_size_mm`
        override the file's material model and [sample] mesh_size_mm."""
        scene, mat = load_scene(name_or_path, model)
        s = section(scene, "sample", SAMPLE)
        ld = section(scene, "loading", LOADING)
        imp = section(scene, "imperfection", IMPERFECTION)
        band = section(scene, "band", BAND)
        solver = section(scene, "solver", SOLVER)
        out = section(scene, "output", OUTPUT)
        if mesh_size_mm is not None:
            s["mesh_size_mm"] = mesh_size_mm
        _validate(s, ld, imp, band, solver)
        sa, sr = 1e3 * ld["sigma_a_kPa"], 1e3 * ld["sigma_r_kPa"]
        szz = sr if ld["sigma_zz"] == "sigma_r" else mat.nu * (sa + sr)
        total = _total_time(ld)
        weak = None
        if imp["kind"] == "weak-disc":
            weak = replace(mat, mu_l=float(imp["mu_l"]))
        mat.check_plane_strain()          # warns when mu_u + beta can leave the plane-strain cone
        return cls(mat, weak, 1e-3 * s["width_mm"], 1e-3 * s["height_mm"], 1e-3 * s["mesh_size_mm"],
                   int(s["degree"]), s["platens"] == "rough", s["mesh_algorithm"], sa, sr, szz, float(ld["axial_strain"]),
                   int(ld["steps"]), ld["time_scale"], float(total),
                   tuple(1e-3 * float(c) for c in imp["center_mm"]), 1e-3 * float(imp["radius_mm"]),
                   1e-3 * float(imp["refine_mm"]), band, solver, int(out["frames"]), scene["_path"])

    def with_regularization(self, eta):
        """This setup with [solver] regularization_eta = `eta` (unchecked: see `regularized`)."""
        return replace(self, solver={**self.solver, "regularization_eta": eta})

    @property
    def model(self):
        return self.material.model

    @property
    def initial_stress(self):
        """Mandel row [xx, yy, zz, √2xy] [Pa] of the consolidated state (stage 1)."""
        return np.array([self.sigma_r, self.sigma_a, self.sigma_zz, 0.0])

    @property
    def axial_rate(self):
        """Global compressive axial strain rate [1/time]."""
        return self.axial_strain_end / self.total_time

    def axial_strain(self, t):
        return self.axial_rate * t

    def top_displacement(self, t):
        """uy of the top platen [m] at time t (< 0: moving down)."""
        return -self.axial_strain(t) * self.height

    def solved_materials(self):
        """(material, weak material) actually handed to the solver: the scene's, except that the
        rate-independent model gets the vanishing viscous regularization (`regularized`)."""
        eta = float(self.solver["regularization_eta"])
        return regularized(self.material, eta), None if self.weak is None else regularized(self.weak, eta)

    def describe(self):
        return {"scene": self.scene_path, "model": self.model, "width_m": self.width, "height_m": self.height,
                "mesh_size_m": self.h, "degree": self.degree, "platens": "rough" if self.rough else "smooth",
                "mesh_algorithm": self.mesh_algorithm,
                "time_scale": self.time_scale, "total_time": self.total_time, "axial_rate": self.axial_rate,
                "initial_stress_Pa": self.initial_stress.tolist(),
                "regularization_eta": float(self.solver["regularization_eta"]) if self.model == "rate-independent" else 0.0}


def _validate(s, ld, imp, band, solver):
    """Refuse, by name, the first value of the scene's tables outside its allowed range."""
    require("sample.platens", s["platens"], s["platens"] in ("smooth", "rough"), "'smooth' or 'rough'")
    require("sample.degree", s["degree"], s["degree"] in (1, 2), "1 or 2")
    require("sample.mesh_algorithm", s["mesh_algorithm"], s["mesh_algorithm"] in ALGORITHMS,
            " or ".join(map(repr, ALGORITHMS)))
    for key in ("width_mm", "height_mm", "mesh_size_mm"):
        require(f"sample.{key}", s[key], isinstance(s[key], (int, float)) and s[key] > 0, "> 0 (mm)")
    for key in ("sigma_a_kPa", "sigma_r_kPa"):
        require(f"loading.{key}", ld[key], ld[key] < 0, "< 0 (compression, kPa)")
    require("loading.axial_strain", ld["axial_strain"], 0 < ld["axial_strain"] < 0.5, "in (0, 0.5)")
    require("loading.steps", ld["steps"], isinstance(ld["steps"], int) and ld["steps"] >= 1, "an integer >= 1")
    require("loading.time_scale", ld["time_scale"], ld["time_scale"] in ("pseudo", "physical"),
            "'pseudo' or 'physical'")
    require("loading.sigma_zz", ld["sigma_zz"], ld["sigma_zz"] in ("sigma_r", "elastic"),
            "'sigma_r' or 'elastic'")
    require("imperfection.kind", imp["kind"], imp["kind"] in ("weak-disc", "none"), "'weak-disc' or 'none'")
    require("solver.max_cuts", solver["max_cuts"], int(solver["max_cuts"]) >= 0, ">= 0")
    require("solver.snap_back", solver["snap_back"], solver["snap_back"] in ("lateral", "stop"),
            "'lateral' (hand over to lateral-expansion control) or 'stop'")
    require("solver.max_steps_factor", solver["max_steps_factor"],
            isinstance(solver["max_steps_factor"], int) and solver["max_steps_factor"] >= 1, "an integer >= 1")
    require("solver.regularization_eta", solver["regularization_eta"], solver["regularization_eta"] >= 0,
            ">= 0 (mu_bar per unit shear rate)")
    require("band.k", band["k"], band["k"] > 1, "> 1")
    require("band.onset_radius_mm", band["onset_radius_mm"], band["onset_radius_mm"] > 0, "> 0 (mm)")


def _total_time(ld):
    """Duration of the test: `pseudo_duration` units of pseudo-time, or seconds at the physical rate."""
    if ld["time_scale"] == "pseudo":
        require("loading.pseudo_duration", ld["pseudo_duration"],
                isinstance(ld["pseudo_duration"], (int, float)) and 0 < ld["pseudo_duration"] < 1e12,
                "> 0 (units of pseudo-time, in which rate_star is given)")
        return float(ld["pseudo_duration"])
    require("loading.physical_rate_per_hour", ld["physical_rate_per_hour"],
            ld["physical_rate_per_hour"] > 0, "> 0 (axial strain per hour)")
    return ld["axial_strain"] / (ld["physical_rate_per_hour"] / 3600.0)


def regularized(mat, eta):
    """The rate-independent model with a vanishing linear viscosity: μ̄ = μ̄l + η ε̇s.

    Plain Newton stalls where the rate-independent band nucleates (physics notes): the
    equilibrium path jumps there (the band softens faster than the sample unloads), and no
    static iteration can follow a jump.  A viscosity η [time] turns the jump into a fast but
    continuous event in time that Newton and step cut-back can follow.  It is the rate law of
    the paper (Eq 2.10) with μ̄u − μ̄l = η·R and ε̇s* = R = 1e6 /time, linear for every rate met
    here.  As η → 0 the solution tends to the rate-independent one; the scene's Fig 15 runs
    η and 2η to show the curve no longer depends on it.  η = 0 keeps the plain model.
    Other models are returned unchanged."""
    if mat.model != "rate-independent" or eta <= 0:
        return mat
    if not np.isfinite(eta):
        raise ParameterError(f"regularization_eta = {eta!r} is not allowed; expected a finite number >= 0")
    return replace(mat, model="rate-dependent", mu_u=mat.mu_l + eta * _LINEAR_UP_TO, rate_star=_LINEAR_UP_TO)
