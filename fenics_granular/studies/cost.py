"""`study cost`: error against run time (DIR/cost.csv, cost.md, cost.png).

Material point: the triaxial scene (§3) over the number of load steps against a reference
with many more, showing the time-integration order of the backward-Euler return map.
Finite elements (when dolfinx is importable): sweeps over h and Δεa of the plane-strain scene
(`cost_fem`).  Errors: L2 of the stress-ratio curve over εa, at the peak and at the end."""
from __future__ import annotations

import time

from .. import plots
from ..material import triaxial_calibration
from ..material.driver import triaxial
from ..tables import markdown, write_csv
from .convergence import curve_errors, observed_order, pareto

ERRORS = ("error_l2", "error_peak", "error_end", "error_mu_bar_in")
COLUMNS = ("sweep", "setting", "h_or_steps", "wall_time_s") + ERRORS


def triaxial_sweep(steps=(25, 50, 100, 200, 400, 800, 1600), ref_steps=25600, rate=0.002,
                   strain=0.4):
    mat = triaxial_calibration()
    ref = triaxial(mat.law, axial_rate=rate, axial_strain=strain, n_steps=ref_steps)
    rows = []
    for n in steps:
        t0 = time.perf_counter()
        h = triaxial(mat.law, axial_rate=rate, axial_strain=strain, n_steps=n)
        wall = time.perf_counter() - t0
        err = curve_errors(h["axial_strain"], h["stress_ratio"], ref["axial_strain"],
                           ref["stress_ratio"])
        rows.append({"sweep": "triaxial load steps",
                     "setting": f"{n} steps (d eps_a = {strain / n:.2g})",
                     "h_or_steps": strain / n, "wall_time_s": wall, **err,
                     "error_mu_bar_in": abs(h["mu_bar"][-1] - ref["mu_bar"][-1])})
    return rows


def run(args):
    rows = triaxial_sweep(steps=(25, 50, 100, 200, 400) if args.quick else
                          (25, 50, 100, 200, 400, 800, 1600),
                          ref_steps=6400 if args.quick else 25600)
    try:
        from .cost_fem import fem_sweeps
    except ImportError as exc:
        print(f"cost: finite-element sweeps skipped ({exc})")
    else:
        rows += fem_sweeps(args)
    write_csv(args.out / "cost.csv", {c: [r[c] for r in rows] for c in COLUMNS})
    sweeps = sorted({r["sweep"] for r in rows})
    orders = {s: {e: observed_order([r["h_or_steps"] for r in rows if r["sweep"] == s],
                                    [r[e] for r in rows if r["sweep"] == s]) for e in ERRORS}
              for s in sweeps}
    front = [r for s in sweeps for r in pareto([r for r in rows if r["sweep"] == s])]
    text = ["# Error against run time\n", "Observed orders of the error against the sweep variable "
            "(stress ratio: L2 over the run's points / at the peak / at the end; final in-band "
            "mu_bar):\n"]
    text += [f"- {s}: " + " / ".join(f"{o[e]:.2f}" for e in ERRORS) for s, o in orders.items()]
    text += ["\n## All runs\n", markdown(rows, list(COLUMNS)), "\n## Pareto-best settings\n",
             markdown(front, list(COLUMNS))]
    (args.out / "cost.md").write_text("\n".join(text))
    figure(rows, orders, args.out / "cost.png")
    for s, o in orders.items():
        print(f"cost: {s}: observed orders L2 {o['error_l2']:.2f}, peak {o['error_peak']:.2f}, "
              f"end {o['error_end']:.2f}, mu_bar in band {o['error_mu_bar_in']:.2f}")
    print(f"wrote {args.out}/cost.csv, cost.md, cost.png")


def figure(rows, orders, path):
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for k, (s, o) in enumerate(orders.items()):
        r = sorted((r for r in rows if r["sweep"] == s), key=lambda r: r["wall_time_s"])
        t = [x["wall_time_s"] for x in r]
        c = f"C{k}"
        ax.loglog(t, [x["error_l2"] for x in r], "o-", c=c,
                  label=f"{s}: L2 (order {o['error_l2']:.2f})")
        ax.loglog(t, [x["error_peak"] for x in r], "s--", c=c,
                  label=f"{s}: peak (order {o['error_peak']:.2f})")
    ax.set(xlabel="wall time [s]", ylabel="error of the stress ratio -q/p",
           title="Error against run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    plots.save(fig, path)
