"""Granular flow down an infinite slope (§4.1, Figs 10-12): a 1D layer, numpy only (no dolfinx).

Momentum balance (Eq 4.1) over the depth of an infinite layer: no-slip base, traction-free
surface, starting at rest in the solid-like (rigid) state.  μ is read as the stress ratio τ/σn
of the paper's Eq 4.2: a flowing cell carries τ = σn μ(εs, ε̇s) with μ = β(εs) + μ̄(ε̇s)
(Eq 2.11, 2.9, 2.10), ε̇s = |∂v/∂z| (no 1/√3: that factor belongs to the §2 invariants, not used
here) and εs the accumulated ε̇s; steady flow needs μ̄(ε̇s) = tan θ, so a steady profile is linear
with ε̇s = Eq 2.10 inverted at tan θ.  Schemes and their time-step bounds: slope_solver.py.
Calibration (§4.1 is ambiguous; reasons in slope.toml): μ̄l = tan 19°, μ̄u = tan 25° (the text's
second "μ̄l"), β* = tan 3°, ε̇s* = 3.5 /s (the printed "ε̇s* = 3.5" read as the Eq 2.10 rate) and
εs* = 0.5 (not given).  Then: no flow below 19°, flow that arrests up to 21.6° (tan θ < μ̄l + β*),
steady flow from 21.6° to 25°, unbounded acceleration above.

Writes DIR/profiles.csv (time, z, velocity at the profile stations), DIR/surface.csv (time,
surface_velocity), DIR/summary.json and slope.png; with --angles or --figures one folder
DIR/theta_<angle>/ per angle plus fig10_profiles.png, fig11_surface_velocity.png and (with
--figures) fig12_models.png.  Units: SI, angles in degrees.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import ParameterError, require
from ..material.laws import Eq29Dilatancy
from ..material.params import MODELS
from ..tables import write_csv
from .config import load_scene, section
from .slope_solver import SCHEMES, Layer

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


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--angle", type=float, help="inclination θ [degrees]")
    p.add_argument("--angles", nargs="+", type=float, metavar="DEG", help="several inclinations (Figs 10, 11)")
    p.add_argument("--figures", action="store_true",
                   help="Figs 10-12: the scene's angles (unless --angles) and the three models at fig12_angle")
    p.add_argument("--fig12-angle", type=float, help="inclination of Fig 12 [degrees] (default 22)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--scheme", choices=sorted(SCHEMES), help="implicit (default) or paper (Eq 4.2)")
    p.add_argument("--scene", default="slope", help="scene TOML (default: slope.toml, documented)")
    for flag, (_, _, text) in FLAGS.items():
        p.add_argument("--" + flag.replace("_", "-"), type=int if flag == "n_z" else float, help=text)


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
    lt = {k: v for k, v in layer_table.items() if k != "particle_radius"}
    layer = Layer(angle_deg=float(angle_deg), **{**lt, "n_z": int(lt["n_z"])})
    return SCHEMES[scheme_name](layer, mat.beta_law, mat.mu_bar_law)


def choose_dt(scheme, run):
    """The run's time step: the forced one if within the stability bound, else automatic."""
    bound = scheme.dt_bound()
    dt = float(run["dt"])
    if dt > 0.0:
        require("dt", dt, dt <= bound, f"<= {bound:.6g} s, the stability bound of the {scheme.name} scheme "
                f"(see slope_solver.{type(scheme).__name__})")
        return dt, bound
    require("dt_safety", run["dt_safety"], 0 < run["dt_safety"] <= 1, "in (0, 1]")
    return min(run["dt_safety"] * bound, float(run["dt_max"])), bound


def simulate(scheme, dt, t_end, steady_tol, profile_times=()):
    """Step from rest until steady flow, rest, or `t_end`.  Returns a dict of the histories."""
    require("t_end", t_end, t_end > 0, "> 0 s")
    g = scheme.layer.g
    state = scheme.initial()
    times, surface, mean, iterations = [0.0], [0.0], [0.0], []
    weight = scheme.layer.mass / scheme.layer.mass.sum()  # mass average of the moving nodes
    stations = sorted(float(t) for t in profile_times)
    profiles = [(0.0, state.v.copy())]
    quiet, stop = 0, None
    for n in range(1, int(math.ceil(t_end / dt - 1e-9)) + 1):
        new = scheme.step(state, dt)
        acc = np.abs(new.v - state.v).max() / dt
        state = new
        times.append(state.t)
        surface.append(state.v[-1])
        mean.append(np.dot(weight, state.v[1:]))
        iterations.append(state.iterations)
        while stations and state.t >= stations[0] - 1e-9 * dt:
            profiles.append((state.t, state.v.copy()))
            stations.pop(0)
        at_rest = np.abs(state.v).max() <= REST
        steady = state.v[-1] > REST and state.beta.max() <= steady_tol
        quiet = quiet + 1 if acc <= steady_tol * g and (at_rest or steady) else 0
        if quiet >= PATIENCE:
            stop = "rest" if at_rest else "steady"
            break
    if profiles[-1][0] != state.t:
        profiles.append((state.t, state.v.copy()))
    return {"time": np.array(times), "surface": np.array(surface), "mean_velocity": np.array(mean),
            "profiles": profiles, "z": scheme.layer.z,
            "state": state, "stop": stop, "iterations": np.array(iterations), "dt": dt}


def classify(res):
    """static / arrested / steady (stopped early); else arresting, accelerating or transient."""
    vs = res["surface"]
    if vs.max() <= REST:
        return "static"
    if res["stop"] == "rest":
        return "arrested"
    if res["stop"] == "steady":
        return "steady"
    if vs[-1] <= 1e-3 * vs.max():
        return "arresting"  # the rate law makes arrest asymptotic: ε̇s → 0 but never exactly
    return "accelerating" if vs[-1] > vs[-2] else "transient"


def time_to_steady(res, rel=0.01):
    """First time after which the surface velocity stays within `rel` of its steady value."""
    vs, t = res["surface"], res["time"]
    far = np.flatnonzero(np.abs(vs - vs[-1]) > rel * abs(vs[-1]))
    return float(t[far[-1] + 1]) if len(far) else 0.0


def summarize(res, mat, scheme, layer_table, bound):
    layer, s = scheme.layer, res["state"]
    regime = classify(res)
    steady = regime == "steady"
    tan_t = math.tan(layer.theta)
    law = mat.mu_bar_law
    expected = None
    if mat.model != "rate-independent" and mat.mu_l <= tan_t < mat.mu_u:
        expected = float(law.inverse(tan_t))
    rate = np.abs(s.rate)
    mid = layer.n_z // 2
    d = 2.0 * layer_table["particle_radius"]
    dil = mat.dilatancy
    vs, t = res["surface"], res["time"]
    return {
        "angle_deg": layer.angle_deg, "tan_theta": tan_t, "model": mat.model, "scheme": scheme.name,
        "regime": regime, "steady": steady,
        "surface_velocity_steady": float(vs[-1]) if steady else None,
        "shear_rate_steady": float(rate.mean()) if steady else None,
        "shear_rate_eq2_10": expected,
        "shear_rate_spread": float((rate.max() - rate.min()) / rate.mean()) if steady else None,
        "mu_at_steady": float(s.mu.mean()) if steady else None,
        "inertial_number_steady": float(rate[mid] * d / math.sqrt(layer.sigma_n[mid] / layer.rho)) if steady else None,
        "time_to_steady": time_to_steady(res) if steady else None,
        "time_converged": float(t[-1]) if steady else None,
        "final_time": float(t[-1]), "final_surface_velocity": float(vs[-1]),
        "final_surface_acceleration": float((vs[-1] - vs[-2]) / res["dt"]) if len(vs) > 1 else 0.0,
        "max_surface_velocity": float(vs.max()), "layer_height": layer.H,
        "n_steps": int(len(t) - 1), "dt": res["dt"], "dt_bound": bound if math.isfinite(bound) else None,
        "mean_iterations": float(res["iterations"].mean()) if len(res["iterations"]) else 0.0,
        "params": {"mu_l": mat.mu_l, "mu_u": mat.mu_u, "rate_star": mat.rate_star,
                   "beta_star": getattr(dil, "beta_star", None), "eps_star": getattr(dil, "eps_star", None),
                   "rho": layer.rho, "g": layer.g, "H": layer.H, "particle_radius": layer_table["particle_radius"],
                   "n_z": layer.n_z, "dt": res["dt"]},
    }


def write_run(res, summary, folder):
    folder.mkdir(parents=True, exist_ok=True)
    rows = {"time": [], "z": [], "velocity": []}
    for t, v in res["profiles"]:
        rows["time"] += [t] * len(v)
        rows["z"] += list(res["z"])
        rows["velocity"] += list(v)
    write_csv(folder / "profiles.csv", rows)
    stride = max(1, len(res["time"]) // MAX_CSV_ROWS)
    keep = np.unique(np.append(np.arange(0, len(res["time"]), stride), len(res["time"]) - 1))
    write_csv(folder / "surface.csv", {"time": res["time"][keep], "surface_velocity": res["surface"][keep]})
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))


def run_case(mat, layer_table, run_table, angle, folder=None, t_end=None):
    """One inclination: simulate, summarise, write `folder` (if given).  Returns (result, summary)."""
    scheme = make_scheme(mat, layer_table, angle, run_table["scheme"])
    dt, bound = choose_dt(scheme, run_table)
    t0 = time.perf_counter()
    res = simulate(scheme, dt, t_end or run_table["t_end"], run_table["steady_tol"], run_table["profile_times"])
    summary = summarize(res, mat, scheme, layer_table, bound)
    summary["wall_time_s"] = time.perf_counter() - t0
    if folder is not None:
        write_run(res, summary, folder)
    v = summary["final_surface_velocity"]
    print(f"theta {angle:5.2f}° {mat.model:16s} {scheme.name:8s} {summary['regime']:12s} "
          f"v_s {v:.5g} m/s at t {summary['final_time']:.3g} s, dt {dt:.3g} s, "
          f"{summary['wall_time_s']:.1f} s wall", flush=True)
    return res, summary


def run(args):
    from . import slope_plots

    mat, layer_table, run_table, figures = configure(args)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    angles = args.angles or (figures["angles"] if args.figures else None)
    if angles is None:
        if args.angle is None:
            raise ParameterError("angle = None is not allowed; expected --angle DEG, --angles DEG... or --figures")
        res, summary = run_case(mat, layer_table, run_table, args.angle, out)
        slope_plots.single(res, summary, out / "slope.png")
        print(f"wrote {out}/profiles.csv, surface.csv, summary.json, slope.png")
        return 0
    runs = {a: run_case(mat, layer_table, run_table, a, out / f"theta_{a:g}") for a in angles}
    slope_plots.fig10(runs, out / "fig10_profiles.png")
    slope_plots.fig11(runs, mat, out / "fig11_surface_velocity.png")
    everything = {"angles": {f"{a:g}": s for a, (_, s) in runs.items()}}
    if args.figures:
        a12 = figures["fig12_angle"]
        models = {m: run_case(mat.with_model(m), layer_table, run_table, a12,
                              out / f"fig12_theta_{a12:g}" / m, t_end=figures["fig12_t_end"]) for m in MODELS}
        slope_plots.fig12(models, a12, out / "fig12_models.png")
        everything["fig12"] = {m: s for m, (_, s) in models.items()}
    (out / "summary.json").write_text(json.dumps(everything, indent=2))
    print(f"wrote {out}/summary.json, theta_*/ and figures")
    return 0
