"""The triaxial runs at a material point: one load path through `material.driver.triaxial`,
its history.csv and its summary numbers (numpy only)."""
from __future__ import annotations

import time

import numpy as np

from ...material.driver import triaxial
from ...tables import write_csv

COLUMNS = ("time", "axial_strain", "shear_strain", "volumetric_strain", "p", "q", "stress_ratio",
           "sigma1_sigma3", "mu_bar", "beta", "eps_s", "eps_v", "rate", "local_iterations",
           "global_iterations")


def run_one(mat, loading):
    """One triaxial path of `mat` under the [loading] table; the driver's history dict with its
    wall time [s]."""
    t0 = time.perf_counter()
    h = triaxial(mat.law, confining=loading["confining"], axial_rate=loading["axial_rate"],
                 axial_strain=loading["axial_strain"], n_steps=loading["steps"])
    h["wall_time_s"] = time.perf_counter() - t0
    return h


def write_history(h, folder):
    """history.csv of run `h` (the COLUMNS) in `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(folder / "history.csv", {c: h[c] for c in COLUMNS})


def summarize(h, mat, rate):
    """Peak and residual −q/p, Eq 2.10 at `rate` [1/s], iteration counts and wall time of a run."""
    k = int(np.argmax(h["stress_ratio"]))
    return {"axial_rate": rate, "model": mat.model,
            "peak_stress_ratio": float(h["stress_ratio"][k]),
            "shear_strain_at_peak": float(h["shear_strain"][k]),
            "residual_stress_ratio": float(h["stress_ratio"][-1]),
            "eq_2_10_mu_bar": float(mat.mu_bar_law(rate)[0]),
            "final_plastic_volumetric_strain": float(h["eps_v"][-1]),
            "max_local_iterations": int(h["local_iterations"].max()),
            "mean_global_iterations": float(h["global_iterations"].mean()),
            "wall_time_s": h["wall_time_s"]}


def progress(label, h, mat):
    """One line: peak and residual −q/p of run `h`."""
    k = int(np.argmax(h["stress_ratio"]))
    print(f"{label:28s} peak -q/p {h['stress_ratio'][k]:.4f} at eps_s {h['shear_strain'][k]:.4f}, "
          f"residual {h['stress_ratio'][-1]:.4f}, {h['wall_time_s']:.2f} s", flush=True)
