"""The slope run of one inclination: step from rest until steady flow, rest or the end time,
then summarise and write it (numpy only)."""
from __future__ import annotations

import math
import time

import numpy as np

from ...errors import require
from .report import summarize, write_run
from .setup import PATIENCE, REST, choose_dt, make_scheme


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
        new = scheme.next_state(state, dt)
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


def run_case(mat, layer_table, run_table, angle, folder=None, t_end=None):
    """One inclination: simulate, summarise, write `folder` (if given).  Returns (result,
    summary)."""
    scheme = make_scheme(mat, layer_table, angle, run_table["scheme"])
    dt, bound = choose_dt(scheme, run_table)
    t0 = time.perf_counter()
    res = simulate(scheme, dt, t_end or run_table["t_end"], run_table["steady_tol"],
                   run_table["profile_times"])
    summary = summarize(res, mat, scheme, layer_table, bound)
    summary["wall_time_s"] = time.perf_counter() - t0
    if folder is not None:
        write_run(res, summary, folder)
    v = summary["final_surface_velocity"]
    print(f"theta {angle:5.2f}° {mat.model:16s} {scheme.name:8s} {summary['regime']:12s} "
          f"v_s {v:.5g} m/s at t {summary['final_time']:.3g} s, dt {dt:.3g} s, "
          f"{summary['wall_time_s']:.1f} s wall", flush=True)
    return res, summary
