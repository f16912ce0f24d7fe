"""Figures of the infinite slope scene (Figs 10-12 analogues); matplotlib with the Agg backend."""
from __future__ import annotations

import math

import numpy as np

from ... import plots


def _profiles(ax, res, summary):
    plt = plots.pyplot()
    stations = res["profiles"]
    colors = plt.cm.viridis(np.linspace(0, 1, len(stations)))
    for (t, v), c in zip(stations, colors):
        label = f"{t:.3g} s" + (" (steady)" if t == stations[-1][0] and summary["steady"] else "")
        ax.plot(v, res["z"] * 1e3, color=c, label=label)
    ax.set(xlabel="velocity v [m/s]", ylabel="height above base z [mm]",
           title=f"θ = {summary['angle_deg']:g}°, {summary['regime']}")
    ax.legend(fontsize=7)


def single(res, summary, path):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    _profiles(ax[0], res, summary)
    ax[1].plot(res["time"], res["surface"])
    ax[1].set(xlabel="time t [s]", ylabel="surface velocity [m/s]",
              title=f"{summary['model']}, {summary['scheme']}")
    plots.save(fig, path)


def fig10(runs, path):
    """Velocity profiles at the time stations, one panel per inclination."""
    plt = plots.pyplot()
    n = len(runs)
    cols = min(n, 2)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for ax, (angle, (res, summary)) in zip(axes.flat, runs.items()):
        _profiles(ax, res, summary)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Fig 10 analogue: velocity profiles (continuum model)")
    plots.save(fig, path)


def fig11(runs, mat, path):
    """(a) surface velocity vs time for every inclination; (b) the steady states on Eq 2.10."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    steady = []
    for angle, (res, summary) in runs.items():
        ax[0].plot(res["time"], res["surface"], label=f"{angle:g}° ({summary['regime']})")
        if summary["steady"]:
            steady.append((summary["shear_rate_steady"], summary["mu_at_steady"], angle))
    ax[0].set(xlabel="time t [s]", ylabel="surface velocity [m/s]", title="Fig 11 analogue")
    ax[0].legend(fontsize=8)
    law = mat.mu_bar_law
    if steady and mat.model != "rate-independent":
        rates = np.array([s[0] for s in steady])
        rr = np.logspace(math.log10(rates.min()) - 1.5, math.log10(rates.max()) + 1.5, 200)
        ax[1].semilogx(rr, law(rr)[0], "k-", label="Eq 2.10 (input)")
        ax[1].semilogx(rates, [s[1] for s in steady], "o", label="steady states: μ = tan θ")
        for r, m, a in steady:
            ax[1].annotate(f"{a:g}°", (r, m), textcoords="offset points", xytext=(4, -10),
                           fontsize=8)
        ax[1].axhline(mat.mu_u, ls="--", c="grey", lw=0.8)
        ax[1].axhline(mat.mu_l, ls="--", c="grey", lw=0.8)
        ax[1].legend(fontsize=8)
    ax[1].set(xlabel=r"steady shear rate $\dot\epsilon_s = \partial v/\partial z$ [1/s]",
              ylabel=r"$\mu = \tau/\sigma_n$", title="steady strain rates on the residual strength")
    plots.save(fig, path)


def fig12(models, angle, path):
    """Full model vs (a) no dilatancy, (b) no rate effect: surface velocity vs time."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    top = 1.3 * max(models[m][1]["max_surface_velocity"]
                    for m in ("rate-dependent", "no-dilatancy"))
    for a, other in zip(ax, ("no-dilatancy", "rate-independent")):
        for m in ("rate-dependent", other):
            res, s = models[m]
            tts = (f", steady after {s['time_to_steady']:.2g} s" if s["steady"]
                   else f", {s['regime']}")
            a.plot(res["time"], res["surface"], label=m + tts)
        a.set(xlabel="time t [s]", ylabel="surface velocity [m/s]")
        a.legend(fontsize=8)
    ax[0].set_ylim(0, top)
    ax[1].set_yscale("log")  # the rate-independent layer keeps accelerating
    ax[1].set_ylim(1e-3, None)
    ax[0].set_title(f"Fig 12a analogue, θ = {angle:g}°: dilatancy neglected")
    ax[1].set_title(f"Fig 12b analogue, θ = {angle:g}°: rate effect neglected")
    plots.save(fig, path)
