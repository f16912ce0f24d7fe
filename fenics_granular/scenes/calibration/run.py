"""The calibration run: the fits that the data allow, as one report dict (numpy only)."""
from __future__ import annotations

from .fit import (DILATANCY_PARAMS, RESIDUAL_PARAMS, fit_dilatancy, fit_residual_friction,
                  residual_report)


def calibrate(data, fix, method="slope"):
    """Run the fits that the data allow; returns the report dict."""
    report = {"description": data["description"]}
    rates, mu_bar = data["residual"]
    ref = data["reference"]
    if len(rates):
        fit = fit_residual_friction(rates, mu_bar,
                                    {k: v for k, v in fix.items() if k in RESIDUAL_PARAMS})
        if all(k in ref for k in RESIDUAL_PARAMS):
            fit["reference"] = residual_report(rates, mu_bar, ref)
        report["residual_friction"] = fit
    if data["curves"]:
        dfix = {k: v for k, v in fix.items() if k in DILATANCY_PARAMS}
        curves = [(c[1], c[2]) for c in data["curves"]]
        fit = fit_dilatancy(curves, dfix, method)
        if len(curves) > 1 and len(dfix) < 2:  # Remark 7: is dilatancy rate-independent?
            fit["per_curve"] = {c[0]: fit_dilatancy([(c[1], c[2])], dfix, method)["params"]
                                for c in data["curves"]}
        report["dilatancy"] = fit
    report["reference"] = {k: v for k, v in ref.items()}
    return report
