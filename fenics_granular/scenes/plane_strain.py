"""Plane-strain compression with shear banding (§4.2, Figs 13-17); MPI-parallel (dolfinx).

Writes to DIR: history.csv (one row per converged step, flushed), newton.csv (step,
iteration, residual_norm of every Newton iteration of the accepted steps), summary.json,
XDMF + h5 per field (displacement, eps_s, shear_strain_rate, mu_bar, beta, q, p; DG0 cell
averages), fig14_mu_bar_band.png, fig16_shear_strain.png, fig17_q.png, and checkpoint/ for
--restart.  --compare adds the three models and a second mesh in sub-folders and
fig15_stress_ratio.png.  Ratios: sigma1_sigma3 = σa/σr (platen reaction over applied lateral
stress), stress_ratio = −q/p of the sample-average stress.  PETSc options go after `--`:
    mpirun -n 2 python3 demos/plane_strain.py --out out/ps -- -pc_type gamg -ksp_type gmres
"""
from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

import numpy as np

from ..analysis.band import incipient_angle
from ..errors import ParameterError
from ..material.params import MODELS
from ..tables import write_csv
from .plane_strain_setup import PlaneStrainSetup
from .plane_strain_tracking import Tracker, matching_conjugate
from .stepping import Checkpoint, StepControl, SteppingError, advance, load_pieces, truncate_csv

LATERAL_CUTS = 8       # halvings below nominal/2^max_cuts allowed under lateral control
HISTORY = ("step", "time", "axial_strain", "dt", "stress_ratio", "sigma1_sigma3", "axial_stress",
           "lateral_stress", "out_of_plane_stress", "mu_bar_in_band", "mu_bar_out_band", "beta_in_band",
           "beta_out_band", "rate_in_band", "rate_out_band", "band_fraction", "band_angle_deg",
           "det_min", "newton_iterations", "cuts", "lateral_control")


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--scene", default="plane_strain",
                   help="scene TOML (default: plane_strain, 80 x 140 mm; also plane_strain_140x40)")
    p.add_argument("--mesh-size", type=float, metavar="MM", help="element size in mm (default: the scene's)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--restart", action="store_true", help="continue from DIR/checkpoint (any rank count)")
    p.add_argument("--steps", type=int, help="nominal load steps (default: the scene's)")
    p.add_argument("--regularization-eta", type=float, metavar="ETA",
                   help="viscosity of the rate-independent runs, mu_bar = mu_l + ETA * rate "
                        "(default: the scene's [solver] regularization_eta; 0 = plain model)")
    p.add_argument("--compare", action="store_true",
                   help="Fig 15: run all three models, the rate-dependent one also at --fine-mesh, "
                        "and the rate-independent one at twice its regularization")
    p.add_argument("--fine-mesh", type=float, metavar="MM", help="second mesh for --compare (default h/2)")
    p.add_argument("--quiet", action="store_true", help="no per-step progress lines")
    p.add_argument("petsc", nargs=argparse.REMAINDER, help="PETSc options after `--`")


def _comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


def _row(step, t, dt, its, cuts, model, band, acoustic):
    g = model.global_stress()
    seg = band.dominant
    return {"step": step, "time": t, "axial_strain": model.axial_strain(), "dt": dt, **g,
            "mu_bar_in_band": band.mu_bar_in_band, "mu_bar_out_band": band.mu_bar_out_band,
            "beta_in_band": band.beta_in_band, "beta_out_band": band.beta_out_band,
            "rate_in_band": band.rate_in_band, "rate_out_band": band.rate_out_band,
            "band_fraction": band.band_fraction,
            "band_angle_deg": seg.acute_deg if seg else float("nan"),
            "det_min": acoustic["det_min"], "newton_iterations": its, "cuts": cuts,
            "lateral_control": int(model.loading["mode"] == "lateral")}


def run_scene(setup, out, comm=None, restart=False, petsc_options=None, quiet=False):
    """Run one plane-strain test into folder `out`; returns the summary dict (all ranks)."""
    from .plane_strain_model import PlaneStrainModel

    comm = comm or _comm()
    rank0 = comm.rank == 0
    out = Path(out)
    t_start = time.perf_counter()
    model = PlaneStrainModel(setup, comm, petsc_options)
    ck = Checkpoint(out / "checkpoint", comm)
    sv = setup.solver
    # a step that fails at max_cuts under axial control is taken as a snap-back: with snap_back =
    # "lateral" the test goes on under lateral-expansion control (see plane_strain_model), which
    # starts from the last step size and may halve LATERAL_CUTS more times; "stop" ends the run there
    handover = sv["snap_back"] == "lateral"
    max_steps, lateral_steps = int(sv["max_steps_factor"]) * setup.steps, 0

    def step_control(**kw):
        cuts = int(sv["max_cuts"]) + (LATERAL_CUTS if model.loading["mode"] == "lateral" else 0)
        return StepControl(**{"dt_nominal": setup.total_time / setup.steps, "grow": float(sv["grow"]),
                              "easy_iterations": int(sv["easy_iterations"]), **kw, "max_cuts": cuts})

    control = step_control()
    tracker, step, t, wall_before, frames_done = Tracker(), 0, 0.0, 0.0, 0
    hist, newton = out / "history.csv", out / "newton.csv"
    if restart and ck.exists():
        meta, arrays = ck.load()
        model.restore(arrays, meta)
        step, t, wall_before, frames_done = meta["step"], meta["time"], meta["wall_time_s"], meta["frames"]
        lateral_steps = meta.get("lateral_steps", 0)
        # the step size comes from the checkpoint, the limits from the scene (so a run stopped
        # by the cut-back limit can be continued with a larger max_cuts)
        control = step_control(dt=meta["control"]["dt"], cuts=meta["control"]["cuts"])
        tracker = Tracker(meta["tracker"])
        if rank0:
            truncate_csv(hist, "step", step)
            truncate_csv(newton, "step", step)
            for index, files in _frame_files(out).items():   # written after the checkpoint
                if index >= frames_done:
                    for f in files:
                        f.unlink()
        comm.barrier()
    else:
        if rank0:
            for f in (hist, newton, out / "summary.json"):
                f.unlink(missing_ok=True)
            shutil.rmtree(out / "frames", ignore_errors=True)
        comm.barrier()
        fields = model.cell_fields()
        band, acoustic = model.band(fields), model.acoustic(model.band_cells(fields["rate"]))
        if rank0:
            write_csv(hist, _row(0, 0.0, 0.0, 0, 0, model, band, acoustic), mode="a")
        else:
            model.global_stress()          # collective
        frames_done = _save_frame(model, out, 0, 0.0, fields)
    t_end = setup.total_time
    frame_dt = t_end / max(setup.frames, 1)

    def log_cut(t_try, dt, its, reason):
        if rank0 and not quiet:
            print(f"  cut back: step to t = {t_try:.5g} (dt = {dt:.3g}) {reason} after {its} its", flush=True)

    while not model.finished(t):
        try:
            t, dt, its, norms, cuts = advance(t, model.end_time(), control, model.solve, model.accept,
                                              model.reject, log_cut)
        except SteppingError:
            if not (handover and model.loading["mode"] == "axial" and model.switch_to_lateral(t)):
                raise
            # from the last converged step size: the predictor extrapolates that step's increment
            control = step_control(dt=model.last_dt)
            if rank0 and not quiet:
                print(f"  snap-back at eps_a {100 * model.axial_strain():.3f} %: lateral expansion control "
                      f"at {model.loading['rate']:.3g} m/time", flush=True)
            continue
        lateral_steps += model.loading["mode"] == "lateral"
        if lateral_steps > max_steps:
            raise SteppingError(f"{lateral_steps} steps under lateral control by eps_a = {model.axial_strain():.4g}: "
                                f"more than [solver] max_steps_factor = {sv['max_steps_factor']} x the "
                                f"{setup.steps} nominal steps (the path cannot be followed at useful step sizes)")
        if model.resume_axial(t):
            control = step_control(dt=control.dt)
            if rank0 and not quiet:
                print(f"  axial control resumes at eps_a {100 * model.axial_strain():.3f} %", flush=True)
        step += 1
        fields = model.cell_fields()
        band, acoustic = model.band(fields), model.acoustic(model.band_cells(fields["rate"]))
        row = _row(step, t, dt, its, cuts, model, band, acoustic)
        tracker.update(step, row["axial_strain"], acoustic, band, setup, lambda: model.incipient(fields, acoustic))
        if tracker.d["localization"] is None:     # before, the in-band set is a blob: no angle
            row["band_angle_deg"] = float("nan")
        if rank0:
            write_csv(hist, row, mode="a")
            write_csv(newton, {"step": [step] * len(norms), "iteration": list(range(len(norms))),
                               "residual_norm": norms}, mode="a")
        done = model.finished(t)
        if t >= frames_done * frame_dt * (1 - 1e-9) or done:
            frames_done = _save_frame(model, out, frames_done, t, fields)
        wall = wall_before + time.perf_counter() - t_start
        if step % int(sv["checkpoint_every"]) == 0 or done:
            ck.save(step, {"time": t, "wall_time_s": wall, "frames": frames_done, "control": control.as_dict(),
                           "lateral_steps": lateral_steps,
                           "tracker": tracker.d, **model.meta()}, model.arrays())
        if rank0 and not quiet:
            print(f"step {step:4d}  eps_a {100 * row['axial_strain']:6.3f} %  s1/s3 {row['sigma1_sigma3']:7.4f}"
                  f"  -q/p {row['stress_ratio']:.4f}  newton {its:2d}  band {row['band_fraction']:.3f}"
                  f"  elapsed {wall:7.1f} s", flush=True)
    return _finish(model, out, tracker, wall_before + time.perf_counter() - t_start)


def _frame_files(out):
    """{frame index: [its per-rank .npz files]} in out/frames (of any rank count)."""
    by_index = {}
    for f in (out / "frames").glob("rank*of*_frame*.npz"):
        by_index.setdefault(int(f.stem.split("frame")[1]), []).append(f)
    return by_index


def _save_frame(model, out, index, t, fields):
    """Store frame `index` (arrays per rank) for the XDMF written at the end; returns index + 1."""
    folder = out / "frames"
    if model.comm.rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
    model.comm.barrier()
    np.savez(folder / f"rank{model.comm.rank}of{model.comm.size}_frame{index}.npz", time=t,
             **model.frame(fields))
    return index + 1


def _finish(model, out, tracker, wall):
    from ..tables import read_csv
    from . import plane_strain_figures as figs
    from .plane_strain_model import gather_polygons

    comm, setup = model.comm, model.setup
    frames = []
    for _, files in sorted(_frame_files(out).items()):         # any rank count (restarts)
        arr = load_pieces(sorted(files))
        frames.append((float(arr.pop("time")), arr))
    model.write_xdmf(out, frames)
    fields = model.cell_fields()
    band = model.band(fields)
    polys, gathered = gather_polygons(model, fields)
    q_in, q_out = model.in_out_means(fields, "q")
    summary = None
    if comm.rank == 0:
        h = read_csv(out / "history.csv")
        n = read_csv(out / "newton.csv")
        its = h["newton_iterations"][1:]
        loc, onset = tracker.d["localization"], tracker.d["onset"]
        ipk = int(np.argmax(h["sigma1_sigma3"]))
        seg = band.dominant
        measured = {"inclination_deg": seg.inclination_deg} if seg else None
        summary = {
            "model": setup.model, "localized": loc is not None,
            # the fitted dominant segment at the end, reported only once a band was detected
            "band_angle_deg": seg.acute_deg if seg and loc else None,
            "band_inclination_deg": seg.inclination_deg if seg and loc else None,
            "band_segments": [s.__dict__ for s in band.segments],
            "band_width_m": seg.width if seg else None, "band_fraction": band.band_fraction,
            "localization_axial_strain": loc["axial_strain"] if loc else None,
            "band_angle_at_localization_deg": loc["band_angle_deg"] if loc else None,
            # the nucleating band at the acoustic onset step, compare with acoustic_band_angle_deg
            # (reported once a band was detected: a mesh that never localizes has no band)
            "band_angle_at_onset_deg": (incipient_angle(onset["incipient_rays"])
                                        if loc and onset and onset["incipient_rays"] else None),
            "band_onset_rays": onset["incipient_rays"] if loc and onset else None,
            "acoustic_onset_axial_strain": onset["axial_strain"] if onset else None,
            "acoustic_band_angle_deg": matching_conjugate(tracker.d.get("onset_band") or onset, loc or measured),
            "acoustic_band_onset": tracker.d.get("onset_band"),
            "acoustic_band_angle_at_localization_deg": matching_conjugate(loc["acoustic"], loc) if loc else None,
            "acoustic_onset": onset,
            "peak_sigma1_sigma3": float(h["sigma1_sigma3"][ipk]),
            "peak_axial_strain": float(h["axial_strain"][ipk]),
            "residual_sigma1_sigma3": float(h["sigma1_sigma3"][-1]),
            "final_stress_ratio": float(h["stress_ratio"][-1]),
            "mu_bar_in_band_final": band.mu_bar_in_band, "mu_bar_out_band_final": band.mu_bar_out_band,
            "q_in_band_final_Pa": q_in, "q_out_band_final_Pa": q_out,
            "dofs": model.dofs, "cells": int(len(gathered["eps_s"])),
            "ranks": comm.size, "wall_time_s": wall, "steps": int(h["step"][-1]),
            "cut_backs": int(h["cuts"].sum()),
            "mean_newton_iterations": float(its.mean()), "max_newton_iterations": int(its.max()),
            "newton_iterations_total": int(len(n["step"]) - len(its)),
            "setup": setup.describe(),
        }
        (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_default))
        tag = f"{setup.model}, h = {1e3 * setup.h:g} mm"
        figs.fig14(h, out / "fig14_mu_bar_band.png", f"Fig 14: residual friction in/out of the band\n{tag}",
                   loc["axial_strain"] if loc else None)
        figs.end_contours(polys, gathered, out, tag)
        times = np.array([t for t, _ in frames])
        t_onset = h["time"][h["step"] == onset["step"]][0] if onset else -np.inf
        figs.band_evolution(frames, np.interp(times, h["time"], h["axial_strain"]),
                            max(int(np.searchsorted(times, t_onset)) - 1, 0), out / "band_evolution.png",
                            setup.width, setup.height, setup.disc_center, summary["acoustic_band_angle_deg"], tag)
        np.savez(out / "contours.npz", polygons=polys, **gathered)     # for --compare's Fig 17
    return comm.bcast(summary, root=0)


def _json_default(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    raise TypeError(f"not JSON-able: {type(v).__name__}")


def compare_runs(args, comm, petsc):
    """Fig 15: three models on the scene mesh, the rate-dependent model also on a finer mesh,
    the rate-independent one also at twice its regularization; each in its own sub-folder."""
    from . import plane_strain_figures as figs

    base = _overrides(PlaneStrainSetup.from_scene(args.scene, None, args.mesh_size), args)
    h_mm, fine = 1e3 * base.h, args.fine_mesh or 0.5e3 * base.h
    runs = [(m, h_mm, None) for m in MODELS] + [("rate-dependent", fine, None)]
    eta = float(base.solver["regularization_eta"])
    if eta > 0:
        runs.append(("rate-independent", h_mm, 2 * eta))
    labels, summaries = [], {}
    for model, mm, eta_run in runs:
        setup = _overrides(PlaneStrainSetup.from_scene(args.scene, model, mm), args)
        if eta_run is not None:
            setup = _with_eta(setup, eta_run)
        name = f"{model}_h{mm:g}" + (f"_eta{eta_run:g}" if eta_run else "")
        folder = args.out / name
        if args.restart and (folder / "summary.json").exists():
            summaries[name] = json.loads((folder / "summary.json").read_text())
        else:
            summaries[name] = run_scene(setup, folder, comm, args.restart, petsc, args.quiet)
        lab = f"{model}, h = {mm:g} mm" + (f", eta = {eta_run:g}" if eta_run else
                                            (f", eta = {eta:g}" if model == "rate-independent" and eta else ""))
        labels.append((lab, folder / "history.csv"))
    if comm.rank == 0:
        figs.fig15(labels, args.out / "fig15_stress_ratio.png")
        panels = []
        for model in ("rate-dependent", "rate-independent"):
            with np.load(args.out / f"{model}_h{h_mm:g}" / "contours.npz") as c:
                panels.append((f"{model}, h = {h_mm:g} mm", c["polygons"], c["q"]))
        figs.fig17_models(panels, args.out / "fig17_q_models.png")
        (args.out / "compare.json").write_text(json.dumps(summaries, indent=1, default=_json_default))
    return summaries


def _with_eta(setup, eta):
    from dataclasses import replace

    return replace(setup, solver={**setup.solver, "regularization_eta": eta})


def _overrides(setup, args):
    """--steps and --regularization-eta over the scene's values."""
    from dataclasses import replace

    if args.steps:
        setup = replace(setup, steps=args.steps)
    if args.regularization_eta is not None:
        if not args.regularization_eta >= 0:
            raise ParameterError(f"--regularization-eta = {args.regularization_eta!r} is not allowed; "
                                 "expected a number >= 0")
        setup = _with_eta(setup, args.regularization_eta)
    return setup


def run(args):
    from ..fem.snes import options_from_argv

    petsc = options_from_argv([a for a in args.petsc if a != "--"])
    comm = _comm()
    try:
        if args.compare:
            compare_runs(args, comm, petsc)
            return 0
        setup = _overrides(PlaneStrainSetup.from_scene(args.scene, args.model, args.mesh_size), args)
        summary = run_scene(setup, args.out, comm, args.restart, petsc, args.quiet)
    except SteppingError as exc:
        if comm.rank == 0:
            print(f"fenics_granular plane-strain: error: {exc}", flush=True)
        return 3
    if comm.rank == 0:
        print(json.dumps({k: summary[k] for k in ("model", "band_angle_at_onset_deg", "acoustic_band_angle_deg", "band_angle_deg",
                                                  "localization_axial_strain", "acoustic_onset_axial_strain",
                                                  "peak_sigma1_sigma3", "residual_sigma1_sigma3",
                                                  "mu_bar_in_band_final", "mu_bar_out_band_final",
                                                  "mean_newton_iterations", "dofs", "ranks", "wall_time_s")},
                         indent=1, default=_json_default))
    return 0
