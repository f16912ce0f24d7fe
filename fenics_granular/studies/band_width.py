"""`study band-width`: mesh objectivity of the §4.2 band — its width and angles at h = 4, 2, 1,
0.5 mm (`--levels`) for the rate-dependent and rate-independent models of the default scene
(or `--scene`, e.g. plane_strain_gradient; the widths also at εa = 4, 5 and 6 % from the frames),
the exponent of the width against h, and the length a viscous term could set, ℓ ~ c·τ.

Writes DIR/band_width.csv, band_width.md, band_width.png; runs in DIR/runs/ (a finished run is
reused, so the long 1 and 0.5 mm levels can be added later: `--levels 1,0.5`).

Length scale.  Eq 2.10 gives the residual friction a viscosity: q = μ p, so at a shear rate
ε̇s the deviatoric stress has the viscosity η_q = p dμ̄/dε̇s = p (μ̄u − μ̄l) ε̇s*/(ε̇s + ε̇s*)²
[Pa·time], and the elastic deviatoric response (q = 3G εs^e) relaxes over τ = η_q/(3G).  With
inertia a viscous regularization sets a band width ~ c τ, c = √(G/ρ) the shear wave speed
(ρ = RHO, the sand's density: the quasi-static model has none).  Without inertia, as here, a
perturbation grows at the same rate |H|/η_q for every wavelength (H the softening modulus), so
the rate term delays the band but selects no width: the width is the mesh's, exponent ~1 in h.
`length_scale` evaluates τ and c τ at the scene's time unit and at the paper's physical one.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import plots
from ..scenes.plane_strain.setup import PlaneStrainSetup
from ..tables import markdown, read_csv, write_csv
from .convergence import observed_order
from .refinement import row as refinement_row
from .runs import run_plane_strain

LEVELS = (4.0, 2.0, 1.0, 0.5)
WIDTH_STRAINS = (0.04, 0.05, 0.06)       # εa of the frames whose band width is reported too
MODELS = ("rate-dependent", "rate-independent")
RHO = 1650.0                 # kg/m³, dense masonry sand (an assumption: only for c = √(G/ρ))
TIMEOUT = {4.0: 3600, 2.0: 7200, 1.0: 4 * 3600, 0.5: 12 * 3600}     # s per run
COLUMNS = ("model", "h_mm", "ok", "dofs", "band_width_mm", "band_width_4pct_mm",
           "band_width_5pct_mm", "band_width_6pct_mm", "band_angle_deg",
           "band_angle_at_onset_deg", "band_angle_at_onset_ridge_deg",
           "acoustic_band_angle_deg", "band_angle_at_localization_deg",
           "acoustic_band_angle_at_localization_deg",
           "band_dominant_share", "localization_axial_strain", "peak_sigma1_sigma3",
           "residual_sigma1_sigma3", "mu_bar_in_band_final", "mu_bar_out_band_final",
           "mean_newton_iterations", "cut_backs", "wall_time_s", "reason")


def run(args):
    levels = args.levels or (LEVELS[:2] if args.quick else LEVELS)
    scene = args.scene or "plane_strain"
    folder = "" if scene == "plane_strain" else f"{Path(scene).stem}_"
    runs = {(m, h): run_plane_strain(args.out / "runs" / f"{folder}{m}_h{h:g}", scene=scene,
                                     mesh_size=h, model=m, ranks=args.ranks,
                                     timeout=TIMEOUT.get(h, 12 * 3600))
            for h in sorted(levels, reverse=True) for m in MODELS}
    rows = [band_row(m, h, runs) for m in MODELS for h in sorted(levels, reverse=True)]
    slopes = {m: observed_order([r["h_mm"] for r in rows if r["model"] == m and r["ok"]],
                                [r["band_width_mm"] for r in rows if r["model"] == m and r["ok"]])
              for m in MODELS}
    scales = length_scales(PlaneStrainSetup.from_scene(scene), runs)
    write_csv(args.out / "band_width.csv", {c: [r[c] for r in rows] for c in COLUMNS})
    text = [f"# Band width and angle against the mesh, scene {scene}\n",
            markdown(rows, list(COLUMNS)),
            "\nExponent of the band width in h (1: set by the mesh, 0: mesh-objective):\n"]
    text += [f"- {m}: {s:.2f}" for m, s in slopes.items()]
    text += ["\nViscous length of Eq 2.10 (module docstring):\n", markdown(scales)]
    (args.out / "band_width.md").write_text("\n".join(text) + "\n")
    for r in rows:
        print("band-width: " + "  ".join(f"{c} {_fmt(r[c])}" for c in COLUMNS), flush=True)
    for m, s in slopes.items():
        print(f"band-width: {m}: width ~ h^{s:.2f}")
    for s in scales:
        print("band-width: " + "  ".join(f"{k} {_fmt(v)}" for k, v in s.items()))
    figure(rows, slopes, args.out / "band_width.png")
    return 0 if all(r["ok"] for r in rows) else 1


def band_row(model, h, runs):
    """The refinement study's row of one run, with the dominant segment's share, the
    localization strain and the band and acoustic angles at localization."""
    res = runs[model, h]
    r = refinement_row(model, h, res, runs)
    s = res["summary"] or {}
    for key in ("band_dominant_share", "localization_axial_strain",
                "band_angle_at_localization_deg", "acoustic_band_angle_at_localization_deg"):
        r[key] = _num(s.get(key))
    widths = frame_widths(Path(res["out"]), h * 1e-3, bool(s.get("setup", {}).get(
        "gradient_length_m"))) if res["ok"] else {}
    for ea in WIDTH_STRAINS:
        r[f"band_width_{100 * ea:g}pct_mm"] = 1e3 * widths.get(ea, float("nan"))
    return r


def frame_widths(out, h, adaptive, strains=None):
    """{εa: width [m] of the dominant segment} at the XDMF frames nearest to the strains
    `strains` (default WIDTH_STRAINS) of the run in `out` (cell size h [m]; `adaptive`: the
    fit for a band many cells wide, as the gradient scene measures its band)."""
    from ..analysis.band import analyse
    from ..scenes.plane_strain.frames import cell_areas, read_frames

    strains = WIDTH_STRAINS if strains is None else strains
    area = cell_areas(out)
    frames = read_frames(out, ("rate", "mu_bar", "beta"))
    hist = read_csv(out / "history.csv")
    strain_at = np.interp([t for t, _ in frames], hist["time"], hist["axial_strain"])
    widths = {}
    for ea in strains:
        i = int(np.argmin(np.abs(strain_at - ea)))
        if abs(strain_at[i] - ea) > 2.5e-3:
            continue
        f = frames[i][1]
        seg = analyse(f["cell_xy"], area, f["rate"], f["mu_bar"], f["beta"], h,
                      adaptive=adaptive).dominant
        widths[ea] = seg.width if seg else float("nan")
    return widths


def relaxation_time(mat, p, rate):
    """τ = p dμ̄/dε̇s / (3G) [time of the rate law] at mean pressure p [Pa] and shear rate."""
    viscosity = p * (mat.mu_u - mat.mu_l) * mat.rate_star / (rate + mat.rate_star) ** 2
    return viscosity / (3.0 * mat.G)


def length_scales(setup, runs):
    """τ and c τ in the band of the finest finished rate-dependent run: at the scene's time unit
    and with Eq 2.10 read in seconds at the paper's 1.4 %/h, and the ε̇s* [1/s] at which c τ
    would equal that run's band width."""
    done = sorted(h for (m, h), r in runs.items() if m == "rate-dependent" and r["ok"])
    if not done:
        return []
    res = runs["rate-dependent", done[0]]
    hist, s = res["history"], res["summary"]
    p = -float(np.mean(hist["axial_stress"][-1] + hist["lateral_stress"][-1]
                       + hist["out_of_plane_stress"][-1])) / 3
    c = math.sqrt(setup.material.G / RHO)
    width = s["band_width_m"]
    # seconds per time unit
    physical_unit = setup.axial_strain_end / (0.014 / 3600.0) / setup.total_time
    out = []
    for label, unit, rate in (("scene time", physical_unit, float(hist["rate_in_band"][-1])),
                              ("paper, seconds", 1.0,
                               float(hist["rate_in_band"][-1]) / physical_unit)):
        tau = relaxation_time(setup.material, p, rate) * unit
        out.append({"time unit": label, "seconds per unit": unit, "band rate per unit": rate,
                    "p_kPa": p / 1e3, "tau_s": tau, "c_m_s": c, "c_tau_mm": 1e3 * c * tau,
                    "band_width_mm": 1e3 * width,
                    "rate_star_for_width_per_s": setup.material.rate_star / unit
                    * c * tau / width})
    return out


def figure(rows, slopes, path):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for k, m in enumerate(MODELS):
        ok = [r for r in rows if r["model"] == m and r["ok"]]
        h = [r["h_mm"] for r in ok]
        ax[0].loglog(h, [r["band_width_mm"] for r in ok], "o-", c=f"C{k}",
                     label=f"{m} (~h^{slopes[m]:.2f})")
        ax[1].semilogx(h, [r["band_angle_deg"] for r in ok], "o-", c=f"C{k}",
                       label=f"{m}: at the end")
        ax[1].semilogx(h, [r["band_angle_at_onset_deg"] for r in ok], "s--", c=f"C{k}",
                       label=f"{m}: at onset (principal axes)")
        ax[1].semilogx(h, [r["band_angle_at_onset_ridge_deg"] for r in ok], "D--", c=f"C{k}",
                       mfc="none", label=f"{m}: at onset (ridge)")
        ax[1].semilogx(h, [r["band_angle_at_localization_deg"] for r in ok], "^-.", c=f"C{k}",
                       label=f"{m}: at localization")
        ax[1].semilogx(h, [r["acoustic_band_angle_deg"] for r in ok], ":", c=f"C{k}",
                       label=f"{m}: acoustic")
    ax[0].set(xlabel="h [mm]", ylabel="band width [mm]")
    ax[1].axhspan(60, 66, color="0.9", label="experiment 63 ± 3°")
    ax[1].set(xlabel="h [mm]", ylabel="band angle from horizontal [deg]")
    for a in ax:
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    plots.save(fig, path)


def _num(v):
    return float("nan") if v is None else float(v)


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)
