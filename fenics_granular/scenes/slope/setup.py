"""The slope scene's tables and their validation: the scene TOML merged with the command line's
flags, the scheme of one inclination and its time step (numpy only)."""
from __future__ import annotations

from dataclasses import replace

from ...errors import require
from ...material.laws import Eq29Dilatancy
from ..config import load_scene, section
from .solver import SCHEMES, Layer

LAYER = {"rho": 2500.0, "g": 9.81, "H": 0.024, "particle_radius": 1.2e-3, "n_z": 20}
RUN = {"scheme": "implicit", "dt": 0.0, "dt_safety": 0.5, "dt_max": 2e-3, "t_end": 40.0,
       "steady_tol": 1e-9, "profile_times": [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]}
FIGURES = {"angles": [22.0, 23.0, 23.5, 24.0], "fig12_angle": 22.0, "fig12_t_end": 12.0}
PATIENCE = 20         # consecutive quiet steps before a run is called steady (or at rest)
REST = 1e-12          # m/s: velocities below this are rest
MAX_CSV_ROWS = 5000   # surface.csv is thinned to about this many rows
FLAGS = {  # CLI flag -> (table, key, help)
    "mu_l": ("material", "mu_l", "lower residual friction μ̄l [-] (default tan 19°)"),
    "mu_u": ("material", "mu_u", "upper residual friction μ̄u [-] (default tan 25°)"),
    "rate_star": ("material", "rate_star", "Eq 2.10 rate ε̇s* [1/s] (default 3.5)"),
    "beta_star": ("dilatancy", "beta_star", "peak dilatancy β* [-] (default tan 3°)"),
    "eps_star": ("dilatancy", "eps_star", "shear strain at peak dilatancy εs* [-] (default 0.5)"),
    "rho": ("layer", "rho", "bulk density [kg/m³]"),
    "g": ("layer", "g", "gravity [m/s²]"),
    "layer_height": ("layer", "H", "layer height H [m] (default 0.024)"),
    "particle_radius": ("layer", "particle_radius", "particle radius [m] (default 1.2e-3)"),
    "n_z": ("layer", "n_z", "cells over the height"),
    "dt": ("run", "dt", "time step [s]; refused above the scheme's stability bound"),
    "t_end": ("run", "t_end", "final time [s] unless steady earlier"),
    "steady_tol": ("run", "steady_tol", "steady when |acceleration| <= tol g and β <= tol"),
}


def configure(args):
    """Scene file merged with the CLI flags -> (Material, layer dict, run dict, figures dict)."""
    scene, mat = load_scene(args.scene, args.model)
    tables = {"layer": section(scene, "layer", LAYER), "run": section(scene, "run", RUN),
              "figures": section(scene, "figures", FIGURES), "material": {}, "dilatancy": {}}
    for flag, (table, key, _) in FLAGS.items():
        value = getattr(args, flag, None)
        if value is not None:
            tables[table][key] = value
    if args.scheme:
        tables["run"]["scheme"] = args.scheme
    if args.fig12_angle is not None:
        tables["figures"]["fig12_angle"] = args.fig12_angle
    if tables["dilatancy"]:
        require("dilatancy law", type(mat.dilatancy).__name__, isinstance(mat.dilatancy, Eq29Dilatancy),
                "Eq29Dilatancy (from the scene) when --beta-star/--eps-star are given")
        d = {"beta_star": mat.dilatancy.beta_star, "eps_star": mat.dilatancy.eps_star, **tables["dilatancy"]}
        tables["material"]["dilatancy"] = Eq29Dilatancy(**d)
    mat = replace(mat, **tables["material"])
    require("scheme", tables["run"]["scheme"], tables["run"]["scheme"] in SCHEMES, f"one of {sorted(SCHEMES)}")
    return mat, tables["layer"], tables["run"], tables["figures"]


def make_scheme(mat, layer_table, angle_deg, scheme_name):
    """The `solver.SCHEMES[scheme_name]` of a layer at `angle_deg` [°] with `mat`'s laws."""
    lt = {k: v for k, v in layer_table.items() if k != "particle_radius"}
    layer = Layer(angle_deg=float(angle_deg), **{**lt, "n_z": int(lt["n_z"])})
    return SCHEMES[scheme_name](layer, mat.beta_law, mat.mu_bar_law)


def choose_dt(scheme, run):
    """The run's time step: the forced one if within the stability bound, else automatic."""
    bound = scheme.dt_bound()
    dt = float(run["dt"])
    if dt > 0.0:
        require("dt", dt, dt <= bound, f"<= {bound:.6g} s, the stability bound of the {scheme.name} scheme "
                f"(see scenes/slope/solver.py, {type(scheme).__name__})")
        return dt, bound
    require("dt_safety", run["dt_safety"], 0 < run["dt_safety"] <= 1, "in (0, 1]")
    return min(run["dt_safety"] * bound, float(run["dt_max"])), bound
