"""Finite-element sweeps of `study cost`: the plane-strain scene (rate-dependent) over the mesh
size h and over the load step Δεa, each against its own reference (finest h; most steps)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import dolfinx  # noqa: F401  (ImportError here means: no FE sweeps on this machine)

from ..scenes.plane_strain.setup import PlaneStrainSetup
from .convergence import curve_errors
from .runs import run_folder, run_plane_strain

H_LEVELS, H_QUICK = (16.0, 8.0, 4.0, 2.0, 1.0), (16.0, 8.0)
STEPS, STEPS_QUICK = (43, 85, 170, 340), (20, 40, 80)


def fem_sweeps(args, model="rate-dependent"):
    """Rows of the h and the Δεa sweeps of `args.scene` (default plane_strain); the runs in
    args.out/runs (another scene's in args.out/runs/<scene>, so that one folder holds both)."""
    scene = args.scene or "plane_strain"
    own = "" if scene == "plane_strain" else Path(scene).stem   # a scene of its own: its name
    runs = args.out / "runs" / own
    levels, steps = (H_QUICK, STEPS_QUICK) if args.quick else (H_LEVELS, STEPS)

    def run(h, n=None):
        return run_plane_strain(run_folder(runs, mesh_size=h, model=model, steps=n), scene=scene,
                                mesh_size=h, model=model, steps=n, ranks=args.ranks)

    by_h = {h: run(h) for h in levels}
    h_step = levels[0] if args.quick else 4.0
    default = PlaneStrainSetup.from_scene(scene).steps     # that run is the h sweep's
    by_steps = {n: run(h_step, None if n == default else n) for n in steps}
    # references: the finest mesh / most steps that ran to the end
    ok_h = [h for h in levels if by_h[h]["ok"]]
    name = f"plane strain ({own})" if own else "plane strain"
    rows = _rows(f"{name}: mesh size h [mm]", by_h, min(ok_h, default=min(levels)),
                 lambda h: f"h = {h:g} mm", lambda h: h)
    rows += _rows(f"{name}: load step (h = {h_step:g} mm)", by_steps, max(steps),
                  lambda n: f"{n} steps", lambda n: 0.085 / n)
    return rows


def _rows(sweep, runs, ref_key, label, size):
    ref = runs[ref_key]
    rows = []
    for key, res in runs.items():
        if key == ref_key or not (res["ok"] and ref["ok"]):
            if not res["ok"]:
                print(f"cost: {sweep} {label(key)} failed: {res['reason']}")
            continue
        h, r = res["history"], ref["history"]
        err = curve_errors(h["axial_strain"], h["sigma1_sigma3"], r["axial_strain"],
                           r["sigma1_sigma3"])
        mu = abs(_last(h["mu_bar_in_band"]) - _last(r["mu_bar_in_band"]))
        rows.append({"sweep": sweep, "setting": label(key), "h_or_steps": size(key),
                     "wall_time_s": res["summary"]["wall_time_s"], **err, "error_mu_bar_in": mu})
    return rows


def _last(col):
    col = np.asarray(col, float)
    finite = col[np.isfinite(col)]
    return float(finite[-1]) if finite.size else float("nan")
