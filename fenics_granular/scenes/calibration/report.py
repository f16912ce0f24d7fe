"""The calibration report as Markdown tables (parameters; residual points)."""
from __future__ import annotations

from ...tables import markdown


def tables(report):
    """Markdown tables of the parameters and of the residual points."""
    ref = report.get("reference", {})
    rows = []
    for part in ("residual_friction", "dilatancy"):
        fit = report.get(part)
        for k in (fit or {}).get("params", {}):
            se = fit["std_errors"].get(k)
            rows.append({"parameter": k, "fitted": fit["params"][k],
                         "std error": "" if se is None else se,
                         "status": "fixed" if k in fit["fixed"] else "fitted",
                         "reference": ref.get(k, "")})
    text = markdown(rows,
                    ["parameter", "fitted", "std error", "status", "reference"]) if rows else ""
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
        text += (f"\nEq 2.10 rms residual: fit {fit['rms']:.4g}"
                 + (f", reference {refres['rms']:.4g}" if refres else "") + "\n")
    return text
