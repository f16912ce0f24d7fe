"""Figure of the calibration: Eq 2.10 through the residual points (Fig 4b analogue) and, with
curves, Eq 2.9 against dεv/dεs and Eq 2.6 against εv (Fig 5); matplotlib with the Agg backend."""
from __future__ import annotations

import math

import numpy as np

from ... import plots
from ...material.evolution import PeakDilatancy, ResidualFriction
from .fit import dilatancy_samples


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
        law = PeakDilatancy(fit["beta_star"], fit["eps_star"])
        ax_b, ax_v = axes
        for label, es, ev in data["curves"]:
            ax_b.plot(es, dilatancy_samples(es, ev), ".", ms=3, label=f"{label}: dεv/dεs")
            ax_v.plot(es, ev, ".", ms=3, label=label)
        es = np.linspace(0.0, max(c[1].max() for c in data["curves"]), 300)
        ax_b.plot(es, law(es)[0], "k-",
                  label=f"Eq 2.9: β* = {fit['beta_star']:.4g}, εs* = {fit['eps_star']:.4g}")
        x = es / fit["eps_star"]
        ax_v.plot(es, fit["beta_star"] * fit["eps_star"] * math.e * (1 - (1 + x) * np.exp(-x)),
                  "k-", label="Eq 2.6 with Eq 2.9")
        ax_b.set(xlabel=r"$\epsilon_s$", ylabel=r"$\beta$", title="dilatancy (Fig 5b analogue)")
        ax_v.set(xlabel=r"$\epsilon_s$", ylabel=r"$\epsilon_v$ (dilation > 0)",
                 title="Fig 5a analogue")
        ax_b.legend(fontsize=7)
        ax_v.legend(fontsize=7)
    plots.save(fig, path)
