"""Triaxial compression at a material point (§3, Figs 6-8): no dolfinx needed.

Writes DIR/history.csv (time, axial_strain, shear_strain, volumetric_strain, p, q,
stress_ratio = -q/p, mu_bar, beta, local_iterations, ...; tension positive, volumetric_strain
> 0 is dilation) and PNGs.  --rates overlays Fig 6a/6b, --ablation gives Fig 7, and
fig8b_local_convergence.png shows the local Newton residuals (Fig 8b).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import plots
from ..material.driver import triaxial
from ..material.params import MODELS
from ..tables import write_csv
from .config import load_scene, section

LOADING = {"confining": 25e3, "axial_rate": 0.002, "axial_strain": 0.5, "steps": 1000}
COLUMNS = ("time", "axial_strain", "shear_strain", "volumetric_strain", "p", "q", "stress_ratio",
           "sigma1_sigma3", "mu_bar", "beta", "eps_s", "eps_v", "rate", "local_iterations",
           "global_iterations")


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--scene", default="triaxial", help="scene TOML (default: the paper's §3 set-up)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--rate", type=float, help="axial strain rate [1/s] (default from the scene)")
    p.add_argument("--rates", nargs="*", type=float, metavar="R",
                   help="run several rates [1/s] and overlay Fig 6a/6b (no values: the scene's list)")
    p.add_argument("--ablation", action="store_true",
                   help="Fig 7: full model vs no dilatancy vs no rate effect at --rate")
    p.add_argument("--steps", type=int, help="load steps (default from the scene)")


def run_one(mat, loading):
    t0 = time.perf_counter()
    h = triaxial(mat, confining=loading["confining"], axial_rate=loading["axial_rate"],
                 axial_strain=loading["axial_strain"], n_steps=loading["steps"])
    h["wall_time_s"] = time.perf_counter() - t0
    return h


def write_history(h, folder):
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(folder / "history.csv", {c: h[c] for c in COLUMNS})


def run(args):
    scene, mat = load_scene(args.scene, args.model)
    loading = section(scene, "loading", LOADING)
    if args.rate is not None:
        loading["axial_rate"] = args.rate
    if args.steps is not None:
        loading["steps"] = args.steps
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    summary = {}
    if args.rates is not None:
        rates = args.rates or section(scene, "figures", {"rates": []})["rates"]
        runs = {}
        for r in rates:
            runs[r] = run_one(mat, {**loading, "axial_rate": r})
            write_history(runs[r], out / f"rate_{r:g}")
            _progress(f"rate {r:g}/s", runs[r], mat)
        fig_rates(runs, mat, out)
        summary["rates"] = {f"{r:g}": _summary(h, mat, r) for r, h in runs.items()}
    if args.ablation:
        runs = {m: run_one(mat.with_model(m), loading) for m in MODELS}
        for m, h in runs.items():
            write_history(h, out / m)
            _progress(m, h, mat.with_model(m))
        fig_ablation(runs, mat, loading["axial_rate"], out)
        summary["ablation"] = {m: _summary(h, mat.with_model(m), loading["axial_rate"]) for m, h in runs.items()}
    h = run_one(mat, loading)
    write_history(h, out)
    _progress(f"{mat.model} at {loading['axial_rate']:g}/s", h, mat)
    fig_single(h, out)
    fig_local_convergence(h, out)
    summary["run"] = _summary(h, mat, loading["axial_rate"])
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"wrote {out}/history.csv, summary.json and PNGs")


def _summary(h, mat, rate):
    k = int(np.argmax(h["stress_ratio"]))
    return {"axial_rate": rate, "model": mat.model, "peak_stress_ratio": float(h["stress_ratio"][k]),
            "shear_strain_at_peak": float(h["shear_strain"][k]),
            "residual_stress_ratio": float(h["stress_ratio"][-1]),
            "eq_2_10_mu_bar": float(mat.mu_bar_law(rate)[0]),
            "final_plastic_volumetric_strain": float(h["eps_v"][-1]),
            "max_local_iterations": int(h["local_iterations"].max()),
            "mean_global_iterations": float(h["global_iterations"].mean()),
            "wall_time_s": h["wall_time_s"]}


def _progress(label, h, mat):
    k = int(np.argmax(h["stress_ratio"]))
    print(f"{label:28s} peak -q/p {h['stress_ratio'][k]:.4f} at eps_s {h['shear_strain'][k]:.4f}, "
          f"residual {h['stress_ratio'][-1]:.4f}, {h['wall_time_s']:.2f} s", flush=True)


def fig_rates(runs, mat, out):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, h in runs.items():
        ax[0].plot(h["shear_strain"], h["stress_ratio"], label=f"{r:g} /s")
    for m, name in ((mat.mu_l, r"$\bar\mu_l$"), (mat.mu_u, r"$\bar\mu_u$")):
        ax[0].axhline(m, ls="--", c="k", lw=0.8)
        ax[0].text(0.0, m, name, va="bottom")
    ax[0].set(xlabel=r"shear strain $\epsilon_s$", ylabel=r"stress ratio $-q/p$", title="Fig 6a analogue")
    ax[0].legend(fontsize=7)
    rr = np.logspace(np.log10(min(runs)) - 1, np.log10(max(runs)) + 1, 200)
    ax[1].semilogx(rr, mat.mu_bar_law(rr)[0], "k-", label="Eq 2.10 (input)")
    ax[1].semilogx(list(runs), [h["stress_ratio"][-1] for h in runs.values()], "^", label="residual, simulated")
    ax[1].set(xlabel=r"axial rate $\dot\epsilon_a$ [1/s]", ylabel=r"$\bar\mu$", title="Fig 6b analogue")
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
