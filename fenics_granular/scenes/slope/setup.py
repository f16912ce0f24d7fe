"""The slope scene's tables and their validation: the scene TOML merged with the command line's
flags, the scheme of one inclination and its time step (numpy only)."""
from __future__ import annotations

from dataclasses import replace

from ...errors import require
from ...material.evolution import PeakDilatancy
from ..config import load_scene
from .schema import SCHEMA
from .solver import SCHEMES, Layer

LAYER, RUN = SCHEMA.defaults("layer"), SCHEMA.defaults("run")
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
    """Scene file merged with the CLI flags -> (Material, layer dict, run dict, figures dict);
    every value is checked by `schema.SCHEMA` (a flag's by its name) before anything runs."""
    given = {flag: getattr(args, flag, None) for flag in FLAGS}
    given.update(scheme=args.scheme, fig12_angle=args.fig12_angle)
    overrides, material = {}, {"material": {}, "dilatancy": {}}
    for flag, value in given.items():
        table, key = FLAGS[flag][:2] if flag in FLAGS else (("run", "scheme") if flag == "scheme"
                                                            else ("figures", "fig12_angle"))
        if value is None:
            continue
        if table in material:
            material[table][key] = value
        else:
            overrides[table, key] = ("--" + flag.replace("_", "-"), value)
    scene, mat = load_scene(args.scene, SCHEMA, args.model, overrides)
    if material["dilatancy"]:
        require("--beta-star/--eps-star", type(mat.dilatancy).__name__,
                isinstance(mat.dilatancy, PeakDilatancy),
                "a PeakDilatancy (law = \"eq29\") in the scene's [material]")
        d = {"beta_star": mat.dilatancy.beta_star, "eps_star": mat.dilatancy.eps_star,
             **material["dilatancy"]}
        material["material"]["dilatancy"] = PeakDilatancy(**d)
    mat = replace(mat, **material["material"])
    return mat, scene["layer"], scene["run"], scene["figures"]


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
        require("dt", dt, dt <= bound,
                f"<= {bound:.6g} s, the stability bound of the {scheme.name} scheme "
                f"(see scenes/slope/solver.py, {type(scheme).__name__})")
        return dt, bound
    require("dt_safety", run["dt_safety"], 0 < run["dt_safety"] <= 1, "in (0, 1]")
    return min(run["dt_safety"] * bound, float(run["dt_max"])), bound
