"""Figures of the triaxial scene: Fig 6 (rates), Fig 7 (ablation), Fig 8b (local convergence)
and the single run's curves; matplotlib with the Agg backend."""
from __future__ import annotations

import numpy as np

from ... import plots


def fig_rates(runs, mat, out):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, h in runs.items():
        ax[0].plot(h["shear_strain"], h["stress_ratio"], label=f"{r:g} /s")
    for m, name in ((mat.mu_l, r"$\bar\mu_l$"), (mat.mu_u, r"$\bar\mu_u$")):
        ax[0].axhline(m, ls="--", c="k", lw=0.8)
        ax[0].text(0.0, m, name, va="bottom")
    ax[0].set(xlabel=r"shear strain $\epsilon_s$", ylabel=r"stress ratio $-q/p$",
              title="Fig 6a analogue")
    ax[0].legend(fontsize=7)
    rr = np.logspace(np.log10(min(runs)) - 1, np.log10(max(runs)) + 1, 200)
    ax[1].semilogx(rr, mat.mu_bar_law(rr)[0], "k-", label="Eq 2.10 (input)")
    ax[1].semilogx(list(runs), [h["stress_ratio"][-1] for h in runs.values()], "^",
                   label="residual, simulated")
    ax[1].set(xlabel=r"axial rate $\dot\epsilon_a$ [1/s]", ylabel=r"$\bar\mu$",
              title="Fig 6b analogue")
    ax[1].legend()
    plots.save(fig, out / "fig6_rates.png")


def fig_ablation(runs, mat, rate, out):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for m, h in runs.items():
        ax[0].plot(h["shear_strain"], h["stress_ratio"], label=m)
        ax[1].plot(h["shear_strain"], h["volumetric_strain"], label=m)
    ax[0].set(xlabel=r"$\epsilon_s$", ylabel=r"$-q/p$", title=f"Fig 7 analogue, {rate:g} /s")
    ax[1].set(xlabel=r"$\epsilon_s$", ylabel=r"$\epsilon_v$ (dilation > 0)")
    ax[0].legend()
    plots.save(fig, out / "fig7_ablation.png")


def fig_single(h, out):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    ax[0].plot(h["shear_strain"], h["stress_ratio"])
    ax[0].set(xlabel=r"$\epsilon_s$", ylabel=r"$-q/p$")
    ax[1].plot(h["shear_strain"], h["volumetric_strain"])
    ax[1].set(xlabel=r"$\epsilon_s$", ylabel=r"$\epsilon_v$")
    ax[2].plot(h["shear_strain"], h["mu_bar"], label=r"$\bar\mu$")
    ax[2].plot(h["shear_strain"], h["beta"], label=r"$\beta$")
    ax[2].set(xlabel=r"$\epsilon_s$")
    ax[2].legend()
    plots.save(fig, out / "triaxial.png")


def fig_local_convergence(h, out):
    """Fig 8b: local residual per iteration at a few strain levels."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(5, 4))
    plastic = np.flatnonzero(h["regime"] == 1)
    for k in plastic[np.linspace(0, len(plastic) - 1, 5).astype(int)] if len(plastic) else []:
        res = h["local_residuals"][k]
        ax.semilogy(range(1, len(res) + 1), np.maximum(res, 1e-17), "o-",
                    label=rf"$\epsilon_s$ = {h['shear_strain'][k]:.3f}")
    ax.set(xlabel="local iteration", ylabel="relative residual |r|/q_tr", title="Fig 8b analogue")
    ax.legend(fontsize=8)
    plots.save(fig, out / "fig8b_local_convergence.png")
