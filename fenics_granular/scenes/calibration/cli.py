"""Calibrate Eq 2.10 (μ̄l, μ̄u, ε̇s*) and Eq 2.9 (β*, εs*) from triaxial data, as in §3.1.

Data file (TOML; example: scenes/calibration/calibrate_dem.toml, the paper's two DEM points):

  [[residual]]            one table per test: residual (critical-state) stress ratio -q/p
  rate = 0.002            shear strain rate ε̇s [1/s] (isochoric triaxial flow: = axial rate)
  mu_bar = 1.05

  [[curve]]               optional, one per test: volumetric vs shear strain (Eq 2.6)
  label = "0.002 /s"
  eps_s = [...]           strictly increasing
  eps_v = [...]           dilation positive (or set eps_v_sign = -1 for compression-positive)
  # or: file = "curve.csv" with columns eps_s, eps_v (relative to the data file)

  [fix]                   optional parameters held fixed, e.g. mu_l = 0.9 (--fix overrides)
  [reference]             optional published values to report residuals for (mu_l, mu_u,
                          rate_star, beta_star, eps_star, source)

Fits by least squares (scenes/calibration/fit.py): Eq 2.10 to the residual points; Eq 2.9 to
β = dεv/dεs by finite differences (§3.1, --dilatancy-method slope) or to εv directly
(integral).  Writes DIR/calibration.json and DIR/calibration.png and prints the tables.
"""
from __future__ import annotations

import json
from pathlib import Path

from ...errors import require
from .data import PARAMS, load_data, parse_fix
from .figures import plot
from .report import tables
from .run import calibrate


def add_arguments(p):
    p.add_argument("--data", required=True, type=Path, help="calibration data (TOML, see above)")
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help=f"hold a parameter fixed (repeatable), NAME in {list(PARAMS)}")
    p.add_argument("--free", action="append", default=[], metavar="NAME",
                   help="fit a parameter that the data file fixes")
    p.add_argument("--dilatancy-method", choices=("slope", "integral"), default="slope",
                   help="slope: Eq 2.9 fitted to dεv/dεs (the paper's); integral: to εv itself")


def run(args):
    data = load_data(args.data)
    fix = dict(data["fix"])
    for name in args.free:
        require("--free", name, name in PARAMS, f"one of {list(PARAMS)}")
        fix.pop(name, None)
    fix.update(parse_fix(args.fix))
    report = calibrate(data, fix, args.dilatancy_method)
    report["data_file"] = str(args.data)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps(report, indent=2))
    plot(report, data, args.out / "calibration.png")
    print(tables(report))
    print(f"wrote {args.out}/calibration.json, calibration.png")
    return 0
