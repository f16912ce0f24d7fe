"""`study refinement`: the plane-strain scene on a sequence of meshes, three models.

Writes DIR/refinement.csv, refinement.md, refinement.png and keeps every run in DIR/runs/.
Measures how far each global stress-ratio curve is from the finest mesh's (L2 over εa), and
band width, band angles (the band as it nucleates at the acoustic onset, the dominant segment
at the end, the acoustic-tensor prediction) and in-band μ̄ against h.  The slope of log(band
width) against log(h) says whether the rate term gives the band a length scale: 1 = the band is
as wide as the mesh allows (no length scale), 0 = mesh-objective width."""
from __future__ import annotations

from .. import plots
from ..material.params import MODELS
from ..tables import markdown, write_csv
from .convergence import curve_errors, observed_order
from .runs import run_folder, run_plane_strain

COLUMNS = ("model", "h_mm", "ok", "dofs", "cells", "wall_time_s", "mean_newton_iterations",
           "cut_backs", "peak_sigma1_sigma3", "residual_sigma1_sigma3", "l2_vs_finest",
           "band_angle_at_onset_deg", "band_angle_at_onset_ridge_deg", "acoustic_band_angle_deg",
           "band_angle_deg", "band_width_mm", "mu_bar_in_band_final", "mu_bar_out_band_final",
           "reason")
# 1 mm: rate-dependent only unless --all-fine (~30 min, 2 ranks)
LEVELS = (16.0, 8.0, 4.0, 2.0, 1.0)
QUICK = (16.0, 8.0)


def run(args, models=MODELS):
    levels = {m: (QUICK if args.quick else LEVELS if m == "rate-dependent" or args.all_fine
                  else LEVELS[:-1])
              for m in models}
    runs = {(m, h): run_plane_strain(run_folder(args.out / "runs", mesh_size=h, model=m),
                                     mesh_size=h, model=m, ranks=args.ranks)
            for m in models for h in levels[m]}
    rows = [row(m, h, runs[m, h], runs) for m in models for h in levels[m]]
    for r in rows:
        print(f"refinement: {r['model']:16s} h {r['h_mm']:4g} mm  {'ok ' if r['ok'] else 'FAILED'} "
              f"dofs {r['dofs']}  {r['wall_time_s']:.0f} s  peak {r['peak_sigma1_sigma3']:.3f}  "
              f"L2 vs finest {r['l2_vs_finest']:.3g}  band at onset "
              f"{r['band_angle_at_onset_deg']:.1f} "
              f"(ridge {r['band_angle_at_onset_ridge_deg']:.1f}) deg "
              f"(acoustic {r['acoustic_band_angle_deg']:.1f}), at the end "
              f"{r['band_angle_deg']:.1f} deg, "
              f"{r['band_width_mm']:.2f} mm  {r['reason']}", flush=True)
    slopes = {m: observed_order([r["h_mm"] for r in rows if r["model"] == m and r["ok"]],
                                [r["band_width_mm"] for r in rows if r["model"] == m and r["ok"]])
              for m in models}
    write_csv(args.out / "refinement.csv", {c: [r[c] for r in rows] for c in COLUMNS})
    text = ["# Mesh refinement, plane-strain scene\n", markdown(rows, list(COLUMNS)),
            "\nSlope of log(band width) against log(h) (1: no length scale, 0: mesh-objective):\n"]
    text += [f"- {m}: {s:.2f}" for m, s in slopes.items()]
    (args.out / "refinement.md").write_text("\n".join(text) + "\n")
    figure(rows, runs, slopes, args.out / "refinement.png")
    for m, s in slopes.items():
        print(f"refinement: {m}: band width ~ h^{s:.2f}")
    return 0 if all(r["ok"] for r in rows) else 1


def row(model, h, res, runs):
    s = res["summary"] or {}
    finest = min((k[1] for k in runs if k[0] == model and runs[k]["ok"]), default=None)
    l2 = float("nan")
    if res["ok"] and finest is not None:
        ref = runs[model, finest]["history"]
        hist = res["history"]
        l2 = curve_errors(hist["axial_strain"], hist["sigma1_sigma3"], ref["axial_strain"],
                          ref["sigma1_sigma3"])["error_l2"]
    nan = float("nan")
    return {"model": model, "h_mm": h, "ok": res["ok"], "dofs": s.get("dofs", 0),
            "cells": s.get("cells", 0), "wall_time_s": res["wall_time_s"],
            "mean_newton_iterations": s.get("mean_newton_iterations", nan),
            "cut_backs": s.get("cut_backs", 0),
            "peak_sigma1_sigma3": s.get("peak_sigma1_sigma3", nan),
            "residual_sigma1_sigma3": s.get("residual_sigma1_sigma3", nan), "l2_vs_finest": l2,
            "band_angle_at_onset_deg": _num(s.get("band_angle_at_onset_deg")),
            "band_angle_at_onset_ridge_deg": _num(s.get("band_angle_at_onset_ridge_deg")),
            "acoustic_band_angle_deg": _num(s.get("acoustic_band_angle_deg")),
            "band_angle_deg": _num(s.get("band_angle_deg")),
            "band_width_mm": 1e3 * _num(s.get("band_width_m")),
            "mu_bar_in_band_final": _num(s.get("mu_bar_in_band_final")),
            "mu_bar_out_band_final": _num(s.get("mu_bar_out_band_final")), "reason": res["reason"]}


def _num(v):
    return float("nan") if v is None else float(v)


# the lower panels of the refinement figure: (axes, column, line style, legend)
SERIES = [((1, 0), "band_angle_deg", "o-", "at the end"),
          ((1, 0), "band_angle_at_onset_deg", "s--", "at onset"),
          ((1, 0), "acoustic_band_angle_deg", ":", "acoustic"),
          ((1, 1), "mu_bar_in_band_final", "o-", "in band"),
          ((1, 1), "mu_bar_out_band_final", "s--", "outside")]


def figure(rows, runs, slopes, path):
    plt = plots.pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    models = sorted({r["model"] for r in rows})
    styles = ["-", "--", "-.", ":", (0, (1, 3))]
    for k, m in enumerate(models):
        hs = sorted((r["h_mm"] for r in rows if r["model"] == m), reverse=True)
        for j, h in enumerate(hs):
            hist = runs[m, h]["history"]
            if hist is not None:
                ax[0, 0].plot(100 * hist["axial_strain"], hist["sigma1_sigma3"], c=f"C{k}",
                              ls=styles[j % len(styles)], label=f"{m}, h = {h:g} mm")
        ok = [r for r in rows if r["model"] == m and r["ok"]]
        h = [r["h_mm"] for r in ok]
        ax[0, 1].loglog(h, [r["band_width_mm"] for r in ok], "o-", c=f"C{k}",
                        label=f"{m} (~h^{slopes[m]:.2f})")
        for axis, key, style, what in SERIES:
            ax[axis].semilogx(h, [r[key] for r in ok], style, c=f"C{k}", label=f"{m}: {what}")
    ax[0, 0].set(xlabel=r"global axial strain $\epsilon_a$ [%]",
                 ylabel=r"$\sigma_1/\sigma_3$ (platen / lateral)")
    ax[0, 0].legend(fontsize=6)
    ax[0, 1].set(xlabel="h [mm]", ylabel="band width [mm]")
    ax[0, 1].legend(fontsize=7)
    ax[1, 0].set(xlabel="h [mm]", ylabel="band angle from horizontal [deg]")
    ax[1, 0].legend(fontsize=6)
    ax[1, 1].set(xlabel="h [mm]", ylabel=r"final $\bar\mu$")
    ax[1, 1].legend(fontsize=6)
    plots.save(fig, path)
