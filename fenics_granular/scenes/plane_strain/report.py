"""The end of a plane-strain run: summary.json, the figures (Figs 14, 16, 17, band evolution,
from the XDMF frames written while it ran) and contours.npz (for `--compare`'s Fig 17).

summary.json: the band (dominant segment at the end, segments, width), the nucleating band at
the acoustic onset step and the acoustic prediction, the localization strain, peak/residual
σ1/σ3, final in/out μ̄ and q [Pa], mesh and Newton counts, wall time [s], the peak resident
memory of each rank [MB] and the set-up.
"""
from __future__ import annotations

import io
import json

import numpy as np

from ... import files
from ...analysis.nucleation import incipient_angle
from ...memory import peak_memory_per_rank
from ...tables import read_csv
from .frames import CELL_FIELDS, read_frames
from .tracking import chord_fraction, matching_conjugate


def finish(run, wall):
    """Write the run's summary and figures; returns the summary (all ranks)."""
    specimen, measures, comm, out = run.specimen, run.measures, run.comm, run.out
    fields = measures.cell_fields()
    band = measures.band(fields)
    polys, gathered = gather_polygons(specimen, fields)
    q_in, q_out = measures.in_out_means(fields, "q")
    memory = peak_memory_per_rank(comm)
    summary = None
    if comm.rank == 0:
        h, n = read_csv(out / "history.csv"), read_csv(out / "newton.csv")
        summary = {"model": run.setup.model, **band_summary(run.tracker.d, band, run.setup),
                   **curve_summary(h),
                   "mu_bar_in_band_final": band.mu_bar_in_band,
                   "mu_bar_out_band_final": band.mu_bar_out_band,
                   "q_in_band_final_Pa": q_in, "q_out_band_final_Pa": q_out,
                   **run_summary(h, n, specimen.dofs, len(gathered["eps_s"]), comm.size, wall),
                   "peak_memory_per_rank_MB": memory, "setup": run.setup.describe()}
        figures(run, h, read_frames(out, ("rate",)), polys, gathered, summary)
        buf = io.BytesIO()
        np.savez(buf, polygons=polys, **gathered)
        files.write_atomic(out / "contours.npz", buf.getvalue())      # for --compare's Fig 17
        files.write_atomic(out / "summary.json",
                           json.dumps(summary, indent=1, default=json_default))
    return comm.bcast(summary, root=0)


def band_summary(tracked, band, setup):
    """The measured band at the end and at localization, the nucleating band at the acoustic
    onset and the acoustic predictions [deg] (`tracked`: the `Tracker`'s dict).  The dominant
    segment's share of the in-band weight and its length over the sample's chord along it
    (≈ 1: it crosses the sample) say whether one band carries the deformation."""
    loc, onset = tracked["localization"], tracked["onset"]
    seg = band.dominant
    measured = {"inclination_deg": seg.inclination_deg} if seg else None
    return {
        "localized": loc is not None,
        # the fitted dominant segment at the end, reported only once a band was detected
        "band_angle_deg": seg.acute_deg if seg and loc else None,
        "band_inclination_deg": seg.inclination_deg if seg and loc else None,
        "band_segments": [s.__dict__ for s in band.segments],
        "band_dominant_share": seg.weight_fraction if seg and loc else None,
        "band_dominant_chord_fraction":
            chord_fraction(seg, setup.width, setup.height) if seg and loc else None,
        "band_width_m": seg.width if seg else None, "band_fraction": band.band_fraction,
        "localization_axial_strain": loc["axial_strain"] if loc else None,
        "band_angle_at_localization_deg": loc["band_angle_deg"] if loc else None,
        # the nucleating band at the acoustic onset step, compare with acoustic_band_angle_deg
        # (reported once a band was detected: a mesh that never localizes has no band)
        "band_angle_at_onset_deg": (incipient_angle(onset["incipient_rays"])
                                    if loc and onset and onset["incipient_rays"] else None),
        "band_onset_rays": onset["incipient_rays"] if loc and onset else None,
        # the same band read by the ridge model (analysis.nucleation; older checkpoints lack it)
        "band_angle_at_onset_ridge_deg": (incipient_angle(onset["ridge_rays"])
                                          if loc and onset and onset.get("ridge_rays") else None),
        "band_onset_ridge_rays": onset.get("ridge_rays") if loc and onset else None,
        "acoustic_onset_axial_strain": onset["axial_strain"] if onset else None,
        "acoustic_band_angle_deg": matching_conjugate(tracked.get("onset_band") or onset, loc
                                                      or measured),
        "acoustic_band_onset": tracked.get("onset_band"),
        "acoustic_band_angle_at_localization_deg":
            matching_conjugate(loc["acoustic"], loc) if loc else None,
        "acoustic_onset": onset,
        **short_wave_summary(tracked),
    }


def short_wave_summary(tracked):
    """A gradient law's run: whether the tangent at fixed ε̄ stayed elliptic, and where it first
    did not (`Tracker`); nothing for a local law."""
    if "short_wave_loss" not in tracked:
        return {}
    loss = tracked["short_wave_loss"]
    return {"short_wave_elliptic": loss is None, "short_wave_loss": loss}


def curve_summary(h):
    """Peak and residual of the σ1/σ3 curve of history `h`."""
    ipk = int(np.argmax(h["sigma1_sigma3"]))
    return {"peak_sigma1_sigma3": float(h["sigma1_sigma3"][ipk]),
            "peak_axial_strain": float(h["axial_strain"][ipk]),
            "residual_sigma1_sigma3": float(h["sigma1_sigma3"][-1]),
            "final_stress_ratio": float(h["stress_ratio"][-1])}


def run_summary(h, n, dofs, cells, ranks, wall):
    """Size and cost of the run: dofs, cells, ranks, wall time [s], steps, cut-backs and Newton
    iterations (history `h`, Newton log `n`)."""
    its = h["newton_iterations"][1:]
    return {"dofs": dofs, "cells": int(cells), "ranks": ranks, "wall_time_s": wall,
            "steps": int(h["step"][-1]), "cut_backs": int(h["cuts"].sum()),
            "mean_newton_iterations": float(its.mean()), "max_newton_iterations": int(its.max()),
            "newton_iterations_total": int(len(n["step"]) - len(its))}


def figures(run, h, frames, polys, gathered, summary):
    """Figs 14, 16, 17 and the band evolution into the run's folder (rank 0)."""
    from . import figures as figs

    setup, out, tracked = run.setup, run.out, run.tracker.d
    loc, onset = tracked["localization"], tracked["onset"]
    tag = f"{setup.model}, h = {1e3 * setup.h:g} mm"
    figs.fig14(h, out / "fig14_mu_bar_band.png",
               f"Fig 14: residual friction in/out of the band\n{tag}",
               loc["axial_strain"] if loc else None)
    figs.end_contours(polys, gathered, out, tag)
    times = np.array([t for t, _ in frames])
    t_onset = h["time"][h["step"] == onset["step"]][0] if onset else -np.inf
    figs.band_evolution(frames, np.interp(times, h["time"], h["axial_strain"]),
                        max(int(np.searchsorted(times, t_onset)) - 1, 0),
                        out / "band_evolution.png", setup.width, setup.height, setup.disc_center,
                        summary["acoustic_band_angle_deg"], tag)


def gather_polygons(specimen, fields):
    """(polygons (n, nv, 2) [m], {cell field: (n,) values}) of all cells on rank 0 (None
    elsewhere), for the contour figures and contours.npz (the final cell fields)."""
    from .figures import cell_polygons

    polys = cell_polygons(specimen.sample.mesh, specimen.rule.n_cells)
    parts = specimen.comm.gather((polys, {k: fields[k] for k in CELL_FIELDS}), root=0)
    if specimen.comm.rank != 0:
        return None, None
    return (np.concatenate([p[0] for p in parts]),
            {k: np.concatenate([p[1][k] for p in parts]) for k in CELL_FIELDS})


def json_default(v):
    """numpy scalars as Python numbers, non-finite floats as null (for `json.dumps`)."""
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    raise TypeError(f"not JSON-able: {type(v).__name__}")


# Mooney et al. 1998, paper §4.2
EXPERIMENT = {"localization_axial_strain": 0.03, "band_angle_deg": 63.0}


def against_experiment(s):
    """Lines comparing a summary `s` with the experiment of §4.2 (a dominant band at 63° when
    εa ≈ 3 %) and its nucleating band with the acoustic (Rudnicki–Rice) prediction."""
    if not s.get("localized"):
        return ["against the experiment (paper §4.2): no band localized in this run"]
    loc, angle = s["localization_axial_strain"], s["band_angle_deg"]
    acoustic = s["acoustic_band_angle_deg"]
    loc_x, angle_x = EXPERIMENT["localization_axial_strain"], EXPERIMENT["band_angle_deg"]
    lines = ["against the experiment (Mooney et al. 1998, paper §4.2):",
             f"  localization at eps_a   {100 * loc:.2f} %   experiment ≈ {100 * loc_x:g} %  "
             f"({100 * (loc - loc_x):+.2f} %)",
             f"  band at the end         {angle:.1f}°    experiment {angle_x:g}°     "
             f"({angle - angle_x:+.1f}°; dominant share {s['band_dominant_share']:.2f})"]
    readings = [(name, s.get(key)) for name, key in (("ridge", "band_angle_at_onset_ridge_deg"),
                                                     ("principal axes", "band_angle_at_onset_deg"))]
    readings = [(name, v) for name, v in readings if v is not None]
    if readings and acoustic is not None:
        lines.append("  band as it nucleates    "
                     + ", ".join(f"{v:.1f}° {name} ({v - acoustic:+.1f}°)"
                                 for name, v in readings)
                     + f" against the acoustic {acoustic:.1f}°")
    return lines
