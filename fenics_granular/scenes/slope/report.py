"""What a slope run reports: its regime (static, arrested, steady, ...), the summary numbers
(summary.json) and its CSV files (profiles.csv, surface.csv)."""
from __future__ import annotations

import json
import math

import numpy as np

from ...tables import write_csv
from .setup import MAX_CSV_ROWS, REST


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
        "inertial_number_steady":
            float(rate[mid] * d / math.sqrt(layer.sigma_n[mid] / layer.rho)) if steady else None,
        "time_to_steady": time_to_steady(res) if steady else None,
        "time_converged": float(t[-1]) if steady else None,
        "final_time": float(t[-1]), "final_surface_velocity": float(vs[-1]),
        "final_surface_acceleration": float((vs[-1] - vs[-2]) / res["dt"]) if len(vs) > 1 else 0.0,
        "max_surface_velocity": float(vs.max()), "layer_height": layer.H,
        "n_steps": int(len(t) - 1), "dt": res["dt"],
        "dt_bound": bound if math.isfinite(bound) else None,
        "mean_iterations": float(res["iterations"].mean()) if len(res["iterations"]) else 0.0,
        "params": {"mu_l": mat.mu_l, "mu_u": mat.mu_u, "rate_star": mat.rate_star,
                   "beta_star": getattr(dil, "beta_star", None),
                   "eps_star": getattr(dil, "eps_star", None),
                   "rho": layer.rho, "g": layer.g, "H": layer.H,
                   "particle_radius": layer_table["particle_radius"],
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
    write_csv(folder / "surface.csv",
              {"time": res["time"][keep], "surface_velocity": res["surface"][keep]})
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
