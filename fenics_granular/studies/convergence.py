"""Error measures of a stress-ratio curve against a reference, orders, Pareto fronts."""
from __future__ import annotations

import numpy as np


def curve_errors(x, y, x_ref, y_ref, at=None):
    """L2 (RMS over the run's own points), peak and end errors of y(x) against y_ref(x_ref).

    The reference (finer) is interpolated onto the run's points, not the reverse: interpolating
    a coarse run across the steep elastic rise would measure interpolation, not integration.
    `at`: also the error at that abscissa (e.g. εa = 8.5 %)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    hi = min(x[-1], x_ref[-1])
    inside = (x >= x_ref[0]) & (x <= hi)
    d = y[inside] - np.interp(x[inside], x_ref, y_ref)
    out = {"error_l2": float(np.sqrt(np.mean(d * d))),
           "error_peak": float(abs(np.max(y) - np.max(y_ref))),
           "error_end": float(abs(np.interp(hi, x, y) - np.interp(hi, x_ref, y_ref)))}
    if at is not None:
        out["error_at"] = float(abs(np.interp(at, x, y) - np.interp(at, x_ref, y_ref)))
    return out


def observed_order(h, err):
    """Slope of log(err) against log(h) (least squares over the points with err > 0)."""
    h, err = np.asarray(h, float), np.asarray(err, float)
    ok = err > 0
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])


def pareto(rows, cost="wall_time_s", error="error_l2"):
    """Rows not beaten by another row in both cost and error, cheapest first."""
    best, front = np.inf, []
    for r in sorted(rows, key=lambda r: r[cost]):
        if r[error] < best:
            best = r[error]
            front.append(r)
    return front
