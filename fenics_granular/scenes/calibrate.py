"""Calibrate Eq 2.10 (μ̄l, μ̄u, ε̇s*) and Eq 2.9 (β*, εs*) from triaxial data, as in §3.1.

Data file (TOML; example: calibrate_dem.toml, the paper's two DEM points):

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

Fits by least squares (calibrate_fit.py): Eq 2.10 to the residual points; Eq 2.9 to
β = dεv/dεs by finite differences (§3.1, --dilatancy-method slope) or to εv directly
(integral).  Writes DIR/calibration.json and DIR/calibration.png and prints the tables.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np

from .. import plots
from ..errors import ParameterError, require
from ..material.laws import Eq29Dilatancy, ResidualFriction
from ..tables import markdown, read_csv
from .calibrate_fit import (DILATANCY_PARAMS, RESIDUAL_PARAMS, dilatancy_samples, fit_dilatancy,
                            fit_residual_friction, residual_report)

PARAMS = RESIDUAL_PARAMS + DILATANCY_PARAMS
TOP_KEYS = {"description", "residual", "curve", "fix", "reference"}


def add_arguments(p):
    p.add_argument("--data", required=True, type=Path, help="calibration data (TOML, see above)")
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help=f"hold a parameter fixed (repeatable), NAME in {list(PARAMS)}")
    p.add_argument("--free", action="append", default=[], metavar="NAME",
                   help="fit a parameter that the data file fixes")
    p.add_argument("--dilatancy-method", choices=("slope", "integral"), default="slope",
                   help="slope: Eq 2.9 fitted to dεv/dεs (the paper's); integral: to εv itself")


def parse_fix(items):
    fix = {}
    for item in items:
        name, sep, value = item.partition("=")
        require("--fix", item, sep == "=" and name.strip() in PARAMS, f"NAME=VALUE with NAME in {list(PARAMS)}")
        try:
            fix[name.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--fix {item!r}: value {value!r} is not a number") from None
    return fix


def load_data(path):
    """Read a calibration TOML -> dict(residual=(rates, mu_bar), curves=[(label, eps_s, eps_v)],
    fix={}, reference={})."""
    path = Path(path)
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except OSError as exc:
        raise ParameterError(f"data = {str(path)!r} cannot be read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"data file {path}: {exc}") from None
    unknown = set(data) - TOP_KEYS
    require(f"{path.name} tables", sorted(unknown), not unknown, f"a subset of {sorted(TOP_KEYS)}")
    points = data.get("residual", [])
    for i, pt in enumerate(points):
        require(f"{path.name} [[residual]] #{i + 1}", sorted(pt), {"rate", "mu_bar"} <= set(pt),
                "keys rate [1/s] and mu_bar")
    curves = [_curve(c, i, path) for i, c in enumerate(data.get("curve", []))]
    require(f"{path.name}", "no data", bool(points or curves), "[[residual]] points and/or [[curve]] tables")
    fix = {k: float(v) for k, v in data.get("fix", {}).items()}
    parse_fix([f"{k}={v}" for k, v in fix.items()])  # names checked
    return {"residual": (np.array([p["rate"] for p in points], float), np.array([p["mu_bar"] for p in points], float)),
            "curves": curves, "fix": fix, "reference": dict(data.get("reference", {})),
            "description": data.get("description", "")}


def _curve(c, i, path):
    label = str(c.get("label", f"curve {i + 1}"))
    if "file" in c:
        table = read_csv(path.parent / c["file"])
        require(f"{c['file']} columns", list(table), {"eps_s", "eps_v"} <= set(table), "eps_s and eps_v")
        eps_s, eps_v = table["eps_s"], table["eps_v"]
    else:
        require(f"[[curve]] {label}", sorted(c), {"eps_s", "eps_v"} <= set(c), "eps_s and eps_v arrays (or file)")
        eps_s, eps_v = np.asarray(c["eps_s"], float), np.asarray(c["eps_v"], float)
    sign = c.get("eps_v_sign", 1)
    require(f"[[curve]] {label} eps_v_sign", sign, sign in (1, -1), "1 (dilation positive) or -1")
    dilatancy_samples(eps_s, eps_v)  # validates the grid
    return label, np.asarray(eps_s, float), sign * np.asarray(eps_v, float)


def calibrate(data, fix, method="slope"):
    """Run the fits that the data allow; returns the report dict."""
    report = {"description": data["description"]}
    rates, mu_bar = data["residual"]
    ref = data["reference"]
    if len(rates):
        fit = fit_residual_friction(rates, mu_bar, {k: v for k, v in fix.items() if k in RESIDUAL_PARAMS})
        if all(k in ref for k in RESIDUAL_PARAMS):
            fit["reference"] = residual_report(rates, mu_bar, ref)
        report["residual_friction"] = fit
    if data["curves"]:
        dfix = {k: v for k, v in fix.items() if k in DILATANCY_PARAMS}
        curves = [(c[1], c[2]) for c in data["curves"]]
        fit = fit_dilatancy(curves, dfix, method)
        if len(curves) > 1 and len(dfix) < 2:  # Remark 7: is dilatancy rate-independent?
            fit["per_curve"] = {c[0]: fit_dilatancy([(c[1], c[2])], dfix, method)["params"] for c in data["curves"]}
        report["dilatancy"] = fit
    report["reference"] = {k: v for k, v in ref.items()}
    return report


def tables(report):
    """Markdown tables of the parameters and of the residual points."""
    ref = report.get("reference", {})
    rows = []
    for part in ("residual_friction", "dilatancy"):
        fit = report.get(part)
        for k in (fit or {}).get("params", {}):
            se = fit["std_errors"].get(k)
            rows.append({"parameter": k, "fitted": fit["params"][k], "std error": "" if se is None else se,
                         "status": "fixed" if k in fit["fixed"] else "fitted", "reference": ref.get(k, "")})
    text = markdown(rows, ["parameter", "fitted", "std error", "status", "reference"]) if rows else ""
    fit = report.get("residual_friction")
    if fit:
        refres = fit.get("reference")
        pts = []
        for i, r in enumerate(fit["rates"]):
            row = {"rate [1/s]": r, "mu_bar data": fit["mu_bar"][i], "mu_bar fit": fit["model"][i],
                   "residual": fit["residuals"][i]}
            if "point_rate_star" in fit:
                row["rate_star from this point"] = fit["point_rate_star"][i]
            if refres:
                row["reference model"] = refres["model"][i]
                row["reference residual"] = refres["residuals"][i]
            pts.append(row)
        text += "\n" + markdown(pts)
        text += f"\nEq 2.10 rms residual: fit {fit['rms']:.4g}" + (f", reference {refres['rms']:.4g}" if refres else "") + "\n"
    return text


def plot(report, data, path):
    plt = plots.pyplot()
    parts = [p for p in ("residual_friction", "dilatancy") if p in report]
    ncol = 1 + 2 * ("dilatancy" in parts) - ("residual_friction" not in parts)
    fig, axes = plt.subplots(1, ncol, figsize=(5.2 * ncol, 4.2), squeeze=False)
    axes = list(axes.flat)
    if "residual_friction" in report:
        ax = axes.pop(0)
        fit = report["residual_friction"]
        rates = np.array(fit["rates"])
        rr = np.logspace(math.log10(rates.min()) - 2, math.log10(rates.max()) + 2, 300)
        ax.semilogx(rates, fit["mu_bar"], "ko", label="data")
        p = fit["params"]
        ax.semilogx(rr, ResidualFriction(p["mu_l"], p["mu_u"], p["rate_star"])(rr)[0], "C0-",
                    label=f"fit: ε̇s* = {p['rate_star']:.4g} /s")
        if "reference" in fit:
            q = fit["reference"]["params"]
            ax.semilogx(rr, ResidualFriction(q["mu_l"], q["mu_u"], q["rate_star"])(rr)[0], "C1--",
                        label=f"reference: ε̇s* = {q['rate_star']:.4g} /s")
        ax.set(xlabel=r"shear strain rate $\dot\epsilon_s$ [1/s]", ylabel=r"residual $\bar\mu$",
               title="Eq 2.10 (Fig 4b analogue)")
        ax.legend(fontsize=8)
    if "dilatancy" in report:
        fit = report["dilatancy"]["params"]
        law = Eq29Dilatancy(fit["beta_star"], fit["eps_star"])
        ax_b, ax_v = axes
        for label, es, ev in data["curves"]:
            ax_b.plot(es, dilatancy_samples(es, ev), ".", ms=3, label=f"{label}: dεv/dεs")
            ax_v.plot(es, ev, ".", ms=3, label=label)
        es = np.linspace(0.0, max(c[1].max() for c in data["curves"]), 300)
        ax_b.plot(es, law(es)[0], "k-", label=f"Eq 2.9: β* = {fit['beta_star']:.4g}, εs* = {fit['eps_star']:.4g}")
        x = es / fit["eps_star"]
        ax_v.plot(es, fit["beta_star"] * fit["eps_star"] * math.e * (1 - (1 + x) * np.exp(-x)), "k-",
                  label="Eq 2.6 with Eq 2.9")
        ax_b.set(xlabel=r"$\epsilon_s$", ylabel=r"$\beta$", title="dilatancy (Fig 5b analogue)")
        ax_v.set(xlabel=r"$\epsilon_s$", ylabel=r"$\epsilon_v$ (dilation > 0)", title="Fig 5a analogue")
        ax_b.legend(fontsize=7)
        ax_v.legend(fontsize=7)
    plots.save(fig, path)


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
