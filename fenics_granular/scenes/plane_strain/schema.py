"""The plane-strain scene's schema: every key of its TOML file with type, range, unit and
default (see `scenes.schema`), and the rules between keys.  New keys belong here."""
from __future__ import annotations

from ...block_solver_names import NAMES as LINEAR_SOLVERS
from ...gmsh_algorithms import ALGORITHMS
from ..schema import OPTIONAL, Cross, Key, Schema, between, ge, gt, lt

SCHEMA = Schema("plane-strain", {
    "sample": {
        "width_mm": Key("number", 80.0, gt(0), "mm"),
        "height_mm": Key("number", 140.0, gt(0), "mm"),
        "mesh_size_mm": Key("number", 4.0, gt(0), "mm"),
        "degree": Key("integer", 2, choices=(1, 2)),
        "platens": Key("string", "smooth", choices=("smooth", "rough")),
        "mesh_algorithm": Key("string", "delaunay", choices=tuple(ALGORITHMS)),
        # a .msh written by meshes/rectangle.py (relative to the scene file); "" = mesh in memory
        "mesh_file": Key("string", ""),
    },
    "loading": {
        "sigma_a_kPa": Key("number", -210.0, lt(0), "kPa, compression < 0"),
        "sigma_r_kPa": Key("number", -105.0, lt(0), "kPa, compression < 0"),
        "sigma_zz": Key("string", "sigma_r", choices=("sigma_r", "elastic")),
        "axial_strain": Key("number", 0.085, between(0, 0.5)),
        "steps": Key("integer", 170, ge(1)),
        "time_scale": Key("string", "pseudo", choices=("pseudo", "physical")),
        # "pseudo": the test lasts this many units of the time in which rate_star is given
        "pseudo_duration": Key("number", 1.0, gt(0), "units of pseudo-time"),
        "physical_rate_per_hour": Key("number", 0.014, gt(0), "axial strain per hour"),
    },
    "imperfection": {
        "kind": Key("string", "weak-disc", choices=("weak-disc", "none")),
        "center_mm": Key("numbers", [0.0, 70.0], length=2, unit="mm, [x, y] inside the sample"),
        "radius_mm": Key("number", 6.0, ge(0), "mm"),
        "mu_l": Key("number", 1.10, gt(0)),
        "refine_mm": Key("number", 0.0, ge(0), "mm, 0 = the global size"),
    },
    "band": {
        "k": Key("number", 2.0, gt(1)),
        "localized_ratio": Key("number", 20.0, gt(1)),
        "min_length_fraction": Key("number", 0.5, gt(0)),
        "onset_radius_mm": Key("number", 40.0, gt(0), "mm"),
    },
    "solver": {
        "max_cuts": Key("integer", 8, between(0, 60, (True, True))),
        "snap_back": Key("string", "lateral", choices=("lateral", "stop")),
        "max_steps_factor": Key("integer", 10, ge(1)),
        "grow": Key("number", 1.5, gt(1), "step growth factor"),
        "easy_iterations": Key("integer", 6, ge(0)),
        "checkpoint_every": Key("integer", 1, ge(1), "steps"),
        "regularization_eta": Key("number", 0.0025, ge(0), "mu_bar per unit shear rate"),
        "petsc_options": Key("table", {}),
        # the [u, eps_bar] tangent's solver (fem.block_solvers); not "mumps" only with [gradient]
        "linear_solver": Key("string", "mumps", choices=LINEAR_SOLVERS),
    },
    "output": {
        "frames": Key("integer", 17, ge(1), "XDMF frames over the test"),
    },
    "gradient": {   # the internal length (material.gradient); absent: the paper's local law
        "length_mm": Key("number", OPTIONAL, gt(0), "mm, the internal length ℓ"),
        "g": Key("number", OPTIONAL, gt(0), "gradient modulus, friction per unit εs"),
    },
}, cross=(
    Cross("gradient", "length_mm", lambda t: "length_mm" not in t["gradient"]
          or "g" in t["gradient"],
          lambda t: "a [gradient] g beside it (both, or neither: the local law)"),
    Cross("gradient", "g", lambda t: "g" not in t["gradient"] or "length_mm" in t["gradient"],
          lambda t: "a [gradient] length_mm beside it (both, or neither: the local law)"),
    Cross("sample", "mesh_size_mm", lambda t: t["sample"]["mesh_size_mm"] <= _half_side(t),
          lambda t: f"at most half the sample's smaller side, {_half_side(t):g} mm"),
    Cross("imperfection", "center_mm",
          lambda t: _inside(t["imperfection"]["center_mm"], t["sample"]),
          lambda t: f"a point inside the sample [0, {t['sample']['width_mm']:g}] x "
                    f"[0, {t['sample']['height_mm']:g}] mm"),
    Cross("imperfection", "radius_mm", lambda t: t["imperfection"]["radius_mm"] < _half_side(t),
          lambda t: f"a number >= 0 below half the sample's smaller side, {_half_side(t):g} mm"),
    Cross("imperfection", "refine_mm",
          lambda t: t["imperfection"]["refine_mm"] <= t["sample"]["mesh_size_mm"],
          lambda t: f"0 or at most [sample] mesh_size_mm = {t['sample']['mesh_size_mm']:g} mm"),
    Cross("imperfection", "refine_mm",
          lambda t: not (t["sample"]["mesh_file"] and t["imperfection"]["refine_mm"]),
          lambda t: "0 with [sample] mesh_file (the file holds the mesh)"),
    Cross("solver", "linear_solver", lambda t: t["solver"]["linear_solver"] == "mumps"
          or "length_mm" in t["gradient"],
          lambda t: "'mumps' without a [gradient] table (the others solve the [u, eps_bar] "
                    "block tangent; set petsc_options for the local law's solver)"),
    Cross("solver", "petsc_options", lambda t: all(isinstance(v, (str, int, float, bool))
                                                   for v in t["solver"]["petsc_options"].values()),
          lambda t: "a table of option = string, number or boolean"),
))

# [solver] keys a --restart may change (the cut and step limits; the rest defines the run)
RESTART_FREE = ("max_cuts", "max_steps_factor", "snap_back", "checkpoint_every", "petsc_options",
                "linear_solver")


def _half_side(t):
    return min(t["sample"]["width_mm"], t["sample"]["height_mm"]) / 2


def _inside(xy, sample):
    return 0 <= xy[0] <= sample["width_mm"] and 0 <= xy[1] <= sample["height_mm"]


# command-line overrides: flag -> (table, key)
FLAGS = {"--mesh-size": ("sample", "mesh_size_mm"), "--fine-mesh": ("sample", "mesh_size_mm"),
         "--steps": ("loading", "steps"), "--regularization-eta": ("solver", "regularization_eta"),
         "--linear-solver": ("solver", "linear_solver")}
