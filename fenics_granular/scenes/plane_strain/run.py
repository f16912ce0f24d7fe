"""The step loop of one plane-strain test: `run_scene(setup, out)`.

Each converged step is measured (`Measures`), tracked (`Tracker`), appended to history.csv and
newton.csv (rank 0, one write each), stored as an XDMF frame when due (`FrameStore`) and
checkpointed; a step that fails at nominal/2^max_cuts under axial control is a snap-back,
handed over to lateral control (`Loading`) when [solver] snap_back = "lateral".  `--restart`
resumes from the checkpoint — after `restart.check` found it was written by the same run —
dropping the CSV rows and frames written after it.  One run at a time per folder (`restart.lock`).
"""
from __future__ import annotations

import time
import warnings
from pathlib import Path

from ...errors import RegularizationWarning
from ...files import remove_temporaries
from ...stepping import Checkpoint, StepControl, SteppingError, advance, truncate_csv
from ...stepping.progress import Progress, format_eta
from ...tables import write_csv
from . import restart as restarts
from .frames import FrameStore, remove_outputs
from .loading import Loading
from .measures import Measures
from .report import finish
from .specimen import Specimen
from .tracking import Tracker

LATERAL_CUTS = 8       # halvings below nominal/2^max_cuts allowed under lateral control


def run_scene(setup, out, comm=None, restart=False, petsc_options=None, quiet=False):
    """Run one plane-strain test into folder `out`; returns the summary dict (all ranks).
    Nothing is written before the set-up, the restart's checkpoint (`restart.check`) and the mesh
    have been checked."""
    out, comm = Path(out), comm or world()
    resume = restart and restarts.check(setup, out)
    run = PlaneStrainRun(setup, out, comm, petsc_options, quiet)
    try:
        run.start(resume)
        while not run.loading.finished(run.t):
            if run.advance():
                run.record_step()
        return finish(run, run.wall())
    finally:
        if run.lock is not None:
            run.lock.release()


def world():
    """MPI.COMM_WORLD (mpi4py imported only when a run starts)."""
    from mpi4py import MPI

    return MPI.COMM_WORLD


def history_row(step, t, dt, its, cuts, run, band, acoustic):
    """One history.csv row of the committed step (collective: the global stress)."""
    seg = band.dominant
    short = {k: acoustic[k] for k in ("short_wave_det_min",) if k in acoustic}
    return {"step": step, "time": t, "axial_strain": run.specimen.axial_strain(), "dt": dt,
            **run.measures.global_stress(),
            "mu_bar_in_band": band.mu_bar_in_band, "mu_bar_out_band": band.mu_bar_out_band,
            "beta_in_band": band.beta_in_band, "beta_out_band": band.beta_out_band,
            "rate_in_band": band.rate_in_band, "rate_out_band": band.rate_out_band,
            "band_fraction": band.band_fraction,
            "band_angle_deg": seg.acute_deg if seg else float("nan"),
            "det_min": acoustic["det_min"], **short, "newton_iterations": its, "cuts": cuts,
            "lateral_control": int(run.loading.mode == "lateral")}


class PlaneStrainRun:
    """The specimen, its loading and measures, and the run's files and counters in `out`."""

    def __init__(self, setup, out, comm, petsc_options=None, quiet=False):
        self.t_start = time.perf_counter()      # the wall time includes building the specimen
        self.setup, self.out, self.comm, self.quiet = setup, out, comm, quiet
        self.specimen = Specimen(setup, comm, petsc_options)
        self.loading = Loading(self.specimen)
        self.measures = Measures(self.specimen)
        self.checkpoint, self.frames, self.lock = None, None, None       # `start` opens the folder
        self.history, self.newton = out / "history.csv", out / "newton.csv"
        self.step, self.t, self.wall_before = 0, 0.0, 0.0
        self.frames_done, self.lateral_steps = 0, 0
        self.tracker = Tracker()
        self.progress = Progress(setup.axial_strain_end)
        self.control = self.step_control()
        self.dt, self.its, self.norms, self.cuts = 0.0, 0, [], 0      # of the last step taken

    def wall(self):
        """Wall time of the run so far [s], over its restarts."""
        return self.wall_before + time.perf_counter() - self.t_start

    def say(self, text):
        """A progress line on rank 0 (none with `quiet`)."""
        if self.comm.rank == 0 and not self.quiet:
            print(text, flush=True)

    def step_control(self, **kw):
        """A `StepControl` for the current loading mode: lateral control may halve LATERAL_CUTS
        times more (it starts from the step size at which axial control gave up)."""
        sv = self.setup.solver
        cuts = int(sv["max_cuts"]) + (LATERAL_CUTS if self.loading.mode == "lateral" else 0)
        return StepControl(**{"dt_nominal": self.setup.total_time / self.setup.steps,
                              "grow": float(sv["grow"]),
                              "easy_iterations": int(sv["easy_iterations"]), **kw,
                              "max_cuts": cuts})

    # -- start ------------------------------------------------------------------------------
    def start(self, resume):
        """Take the folder (`restart.lock`), then resume from its checkpoint or start afresh."""
        self.lock = restarts.lock(self.out, self.comm)
        self.checkpoint = Checkpoint(self.out / "checkpoint", self.comm)
        if resume:
            self._resume()
        else:
            self._start_fresh()

    def _resume(self):
        meta, arrays = self.checkpoint.load_last()
        self.specimen.problem.restore(arrays)
        self.loading.load_meta(meta)
        self.step, self.t, self.wall_before, self.frames_done = (meta["step"], meta["time"],
                                                                 meta["wall_time_s"],
                                                                 meta["frames"])
        self.lateral_steps = meta.get("lateral_steps", 0)
        # the step size comes from the checkpoint, the limits from the scene (so a run stopped
        # by the cut-back limit can be continued with a larger max_cuts)
        self.control = self.step_control(dt=meta["control"]["dt"], cuts=meta["control"]["cuts"])
        self.tracker = Tracker(meta["tracker"])
        if self.comm.rank == 0:
            truncate_csv(self.history, "step", self.step)
            truncate_csv(self.newton, "step", self.step)
            remove_temporaries(self.checkpoint.folder)
        self.frames = FrameStore(self.specimen, self.out)
        self.frames.truncate(self.frames_done)          # frames written after the checkpoint

    def _start_fresh(self):
        if self.comm.rank == 0:
            self.checkpoint.clear()               # a stale checkpoint must not be restarted later
            for f in (self.history, self.newton, self.out / "summary.json"):
                f.unlink(missing_ok=True)
            remove_outputs(self.out)
        self.comm.barrier()
        self.frames = FrameStore(self.specimen, self.out)
        fields, band, acoustic = self.measures.measure_step()
        row = history_row(0, 0.0, 0.0, 0, 0, self, band, acoustic)
        if self.comm.rank == 0:
            write_csv(self.history, row, mode="a")
        self.frames_done = self.frames.save_frame(0, 0.0, fields)

    # -- one step ---------------------------------------------------------------------------
    def advance(self):
        """Take one converged step (True), or hand a snap-back over to lateral control (False)."""
        try:
            self.t, self.dt, self.its, self.norms, self.cuts = advance(
                self.t, self.loading.end_time(), self.control, self.loading.solve,
                self.loading.accept, self.loading.reject, self._log_cut)
        except SteppingError:
            if not self._hand_over():
                raise
            return False
        self.lateral_steps += self.loading.mode == "lateral"
        sv = self.setup.solver
        if self.lateral_steps > int(sv["max_steps_factor"]) * self.setup.steps:
            raise SteppingError(f"{self.lateral_steps} steps under lateral control by eps_a = "
                                f"{self.specimen.axial_strain():.4g}: more than [solver] "
                                f"max_steps_factor = {sv['max_steps_factor']} x the "
                                f"{self.setup.steps} nominal steps (the path cannot be followed at "
                                "useful step sizes)")
        if self.loading.resume_axial(self.t):
            self.control = self.step_control(dt=self.control.dt)
            self.say(f"  axial control resumes at eps_a {100 * self.specimen.axial_strain():.3f} %")
        return True

    def _log_cut(self, t_try, dt, its, reason):
        self.say(f"  cut back: step to t = {t_try:.5g} (dt = {dt:.3g}) {reason} after {its} its")

    def _hand_over(self):
        """After a step failed at the cut-back limit: continue under lateral control from the
        last converged step size (the predictor extrapolates that step's increment); False when
        the run must stop (snap_back = "stop", already lateral, or no expansion to follow)."""
        handover = self.setup.solver["snap_back"] == "lateral"
        if not (handover and self.loading.mode == "axial"
                and self.loading.switch_to_lateral(self.t)):
            return False
        self.control = self.step_control(dt=self.loading.last_dt)
        self.say(f"  snap-back at eps_a {100 * self.specimen.axial_strain():.3f} %: lateral "
                 f"expansion control at {self.loading.state['rate']:.3g} m/time")
        return True

    def record_step(self):
        """Measure, track and write the step just taken; frame and checkpoint when due."""
        self.step += 1
        fields, band, acoustic = self.measures.measure_step()
        row = history_row(self.step, self.t, self.dt, self.its, self.cuts, self, band, acoustic)
        self.tracker.record_step(self.step, row["axial_strain"], acoustic, band, self.setup,
                                 lambda: self.measures.incipient(fields, acoustic))
        self._warn_short_wave()
        if self.tracker.d["localization"] is None:     # before, the in-band set is a blob: no angle
            row["band_angle_deg"] = float("nan")
        if self.comm.rank == 0:
            write_csv(self.history, row, mode="a")
            write_csv(self.newton,
                      {"step": [self.step] * len(self.norms),
                       "iteration": list(range(len(self.norms))),
                       "residual_norm": self.norms}, mode="a")
        done = self.loading.finished(self.t)
        frame_dt = self.setup.total_time / max(self.setup.frames, 1)
        if self.t >= self.frames_done * frame_dt * (1 - 1e-9) or done:
            self.frames_done = self.frames.save_frame(self.frames_done, self.t, fields)
        wall = self.wall()
        if self.step % int(self.setup.solver["checkpoint_every"]) == 0 or done:
            self._save_checkpoint(wall)
        self.say(self.progress_line(row, wall))

    def _warn_short_wave(self):
        """Warn once (rank 0) at the step where a gradient law's short waves turned unstable."""
        loss = self.tracker.d.get("short_wave_loss")
        if loss is None or loss["step"] != self.step or self.comm.rank != 0:
            return
        g = self.setup.gradient[1]
        warnings.warn(RegularizationWarning(
            f"the gradient modulus g = {g:g} no longer keeps short waves stable at eps_a = "
            f"{100 * loss['axial_strain']:.3f} % (det A / det A_elastic of the tangent at fixed "
            f"eps_bar = {loss['det_min']:.3g} <= 0): from here the band can narrow with the mesh; "
            "raise [gradient] g (docs/internal_length.md)"), stacklevel=1)

    def progress_line(self, row, wall):
        """The step's line: εa against its target (%), the stresses, Newton, the band, the wall
        time and the ETA from the recent step rate."""
        fraction, eta = self.progress.record(wall, row["axial_strain"])
        return (f"step {self.step:4d}  eps_a {100 * row['axial_strain']:6.3f}/"
                f"{100 * self.setup.axial_strain_end:.2f} % ({100 * fraction:5.1f} %)"
                f"  s1/s3 {row['sigma1_sigma3']:7.4f}  -q/p {row['stress_ratio']:.4f}"
                f"  newton {self.its:2d}"
                f"  band {row['band_fraction']:.3f}  elapsed {wall:7.1f} s  {format_eta(eta)}")

    def _save_checkpoint(self, wall):
        meta = {"time": self.t, "wall_time_s": wall, "frames": self.frames_done,
                "control": self.control.to_meta(),
                "lateral_steps": self.lateral_steps, "tracker": self.tracker.d,
                **self.loading.to_meta(), "run": restarts.record(self.setup)}
        self.checkpoint.save_step(self.step, meta, self.specimen.problem.checkpoint())
