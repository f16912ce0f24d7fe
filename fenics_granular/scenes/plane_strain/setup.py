"""The plane-strain scene as validated numbers (SI), read from its TOML file — no dolfinx here.

Geometry: x ∈ [0, width] lateral, y ∈ [0, height] axial, metres.  Stresses tension positive
[Pa].  Time: the scene's `time_scale` ("pseudo": the test lasts `pseudo_duration` units, in
which rate_star is given; "physical": seconds at the paper's 1.4 %/h).  `axial_strain` in
outputs is the compressive global axial strain −u_top/height (positive in compression, as the
paper's εa).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from ...errors import ParameterError
from ...material.params import Material
from ..config import load_scene
from .schema import FLAGS, RESTART_FREE, SCHEMA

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
    mesh_file: str = ""         # a committed .msh (absolute path), "" = meshed in memory
    gradient: tuple = ()        # (ℓ [m], g) of the internal length, () = the local law

    @classmethod
    def from_scene(cls, name_or_path="plane_strain", model=None, mesh_size_mm=None, flags=None):
        """Read and check a scene (a packaged name or a TOML path) against `schema.SCHEMA`; `model`
        and `mesh_size_mm` override the file's material model and [sample] mesh_size_mm, `flags`
        ({flag: value}, see `schema.FLAGS`) other keys, each named by its flag when refused."""
        flags = dict(flags or {})
        if mesh_size_mm is not None:
            flags.setdefault("--mesh-size", mesh_size_mm)
        overrides = {FLAGS[f]: (f, v) for f, v in flags.items() if v is not None}
        t, mat = load_scene(name_or_path, SCHEMA, model, overrides)
        s, ld, imp, out = t["sample"], t["loading"], t["imperfection"], t["output"]
        flag, h = overrides.get(("sample", "mesh_size_mm"), (None, None))
        if flag and s["mesh_file"]:
            raise ParameterError(f"{flag} = {h!r} is not allowed with a [sample] mesh_file "
                                 f"({t['_path']}: {s['mesh_file']!r}); expected no {flag} (the "
                                 "file is the mesh)")
        sa, sr = 1e3 * ld["sigma_a_kPa"], 1e3 * ld["sigma_r_kPa"]
        szz = sr if ld["sigma_zz"] == "sigma_r" else mat.nu * (sa + sr)
        weak = _weak_material(mat, imp, t["_path"])
        mat.check_plane_strain()          # warns when mu_u + beta can leave the plane-strain cone
        return cls(mat, weak, 1e-3 * s["width_mm"], 1e-3 * s["height_mm"], 1e-3 * s["mesh_size_mm"],
                   s["degree"], s["platens"] == "rough", s["mesh_algorithm"], sa, sr, szz,
                   float(ld["axial_strain"]), ld["steps"], ld["time_scale"], float(_total_time(ld)),
                   tuple(1e-3 * float(c) for c in imp["center_mm"]), 1e-3 * float(imp["radius_mm"]),
                   1e-3 * float(imp["refine_mm"]), t["band"], t["solver"], out["frames"],
                   t["_path"], _mesh_file(s["mesh_file"], t["_path"]), _gradient(t["gradient"]))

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
        material = regularized(self.material, eta)
        return material, None if self.weak is None else regularized(self.weak, eta)

    def solved_laws(self):
        """(law, weak law) handed to the problem: `solved_materials`, each with the internal
        length when the scene has one (`material.gradient.GradientLaw`), else the Materials."""
        mat, weak = self.solved_materials()
        if not self.gradient:
            return mat, weak
        from ...material.gradient import GradientLaw
        length, g = self.gradient
        return tuple(None if m is None else GradientLaw(m.law, length, g) for m in (mat, weak))

    def describe(self):
        return {"scene": self.scene_path, "model": self.model, "width_m": self.width,
                "height_m": self.height, "mesh_size_m": self.h, "degree": self.degree,
                "platens": "rough" if self.rough else "smooth",
                "mesh_algorithm": self.mesh_algorithm,
                "time_scale": self.time_scale, "total_time": self.total_time,
                "axial_rate": self.axial_rate, "initial_stress_Pa": self.initial_stress.tolist(),
                "regularization_eta": (float(self.solver["regularization_eta"])
                                       if self.model == "rate-independent" else 0.0),
                **({"mesh_file": self.mesh_file} if self.mesh_file else {}),
                **({"gradient_length_m": self.gradient[0], "gradient_g": self.gradient[1]}
                   if self.gradient else {})}

    def identity(self):
        """What defines this run, JSON-able: every field but the scene's path, the materials
        in full (a dilatancy table by its values), the mesh file by its SHA-256, and [solver]
        without the keys a restart may change (`schema.RESTART_FREE`)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("material", "weak"):
                value = material_identity(value)
            elif f.name == "solver":
                value = {k: v for k, v in value.items() if k not in RESTART_FREE}
            elif f.name == "mesh_file":
                value = file_sha256(value) if value else ""
            if f.name == "gradient" and not value:
                continue                            # the local law: as before the option existed
            if f.name != "scene_path":
                out[f.name] = value
        return json.loads(json.dumps(out))          # tuples -> lists, as read back from a file


def material_identity(mat):
    """A `Material` as a JSON-able dict (None stays None): its fields, the dilatancy law's
    type and parameters (a table's rows, not the file it came from)."""
    if mat is None:
        return None
    out = {f.name: getattr(mat, f.name) for f in fields(mat) if f.name != "dilatancy"}
    dil = {k: v for k, v in asdict(mat.dilatancy).items() if k != "source"}
    return {**out, "dilatancy": {"law": type(mat.dilatancy).__name__, **dil}}


def file_sha256(path):
    """SHA-256 hex digest of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _total_time(ld):
    """Duration of the test: `pseudo_duration` units of pseudo-time, or seconds at the physical
    rate."""
    if ld["time_scale"] == "pseudo":
        return float(ld["pseudo_duration"])
    return ld["axial_strain"] / (ld["physical_rate_per_hour"] / 3600.0)


def _gradient(table):
    """(ℓ [m], g) from the [gradient] table, () without one."""
    return (1e-3 * float(table["length_mm"]), float(table["g"])) if table else ()


def _weak_material(mat, imp, path):
    """The weak disc's material (None without a disc); its mu_l refused by name."""
    if imp["kind"] != "weak-disc":
        return None
    try:
        return replace(mat, mu_l=float(imp["mu_l"]))
    except ParameterError as exc:
        raise ParameterError(f"{path}: [imperfection] mu_l = {imp['mu_l']!r} is not allowed with "
                             f"the [material] friction ({exc})") from None


def _mesh_file(name, scene_path):
    """Absolute path of [sample] mesh_file (relative to the scene file), "" for none."""
    if not name:
        return ""
    path = Path(name) if Path(name).is_absolute() else Path(scene_path).parent / name
    if not path.is_file():
        raise ParameterError(f"{scene_path}: [sample] mesh_file = {name!r} is not allowed; "
                             f"expected a .msh file written by meshes/rectangle.py ({path} does "
                             "not exist)")
    return str(path.resolve())


def check_mesh_extent(setup, width, height):
    """Refuse a [sample] mesh_file whose extent [m] is not the scene's width x height."""
    if (abs(width - setup.width) > 1e-9 * setup.width
            or abs(height - setup.height) > 1e-9 * setup.height):
        raise ParameterError(f"{setup.scene_path}: [sample] mesh_file = {setup.mesh_file!r} is not "
                             f"allowed; expected a mesh of the scene's {1e3 * setup.width:g} x "
                             f"{1e3 * setup.height:g} mm (it is {1e3 * width:g} x {1e3 * height:g} "
                             "mm)")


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
        raise ParameterError(f"regularization_eta = {eta!r} is not allowed; expected a finite "
                             "number >= 0")
    return replace(mat, model="rate-dependent", mu_u=mat.mu_l + eta * _LINEAR_UP_TO,
                   rate_star=_LINEAR_UP_TO)
