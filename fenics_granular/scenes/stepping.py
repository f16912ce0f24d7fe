"""Adaptive load stepping with cut-back, per-step flushing and checkpoint/restart.

Lives in `scenes/` (not `fem/stepping.py`) because it only drives a solver through a small
callback interface and knows nothing of dolfinx:

    solve(t_new, dt) -> (converged, iterations, residual_norms)   # must leave state untouched
    accept()                                                       # commit the converged step
    reject()                                                       # roll back to the committed

Rules: a diverged step is halved and retried; a step that would need to be smaller than
nominal/2**max_cuts stops the run with `SteppingError` (so a run never crawls on with
vanishing steps); a non-converged step is never accepted or written.  After an
easy step (<= `easy_iterations` Newton iterations) the step grows by `grow`, never beyond the
nominal one; the last step is shortened to land exactly on the end time.  The sequence of
step sizes depends only on the Newton outcomes, so a restart repeats the same steps.

`Checkpoint` writes one ``.npz`` per rank plus a JSON pointer (written last, atomically):
a run killed at any moment restarts from the last complete checkpoint, on any rank count
(`load` returns all ranks' rows; `fem.checkpoint.restore` matches them by position).
"""
from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np


class SteppingError(RuntimeError):
    """The load step could not be converged after the allowed number of cut-backs."""


@dataclass
class StepControl:
    """Step-size state (all in the scene's time unit)."""

    dt_nominal: float
    max_cuts: int = 8
    grow: float = 1.5
    easy_iterations: int = 4
    dt: float = 0.0
    cuts: int = 0               # consecutive halvings of the current step

    def __post_init__(self):
        if self.dt <= 0:
            self.dt = self.dt_nominal

    def next_dt(self, t, t_end):
        dt = min(self.dt, t_end - t)
        if t_end - (t + dt) < 1e-9 * self.dt_nominal:   # never leave a sliver at the end
            dt = t_end - t
        return dt

    @property
    def dt_min(self):
        return self.dt_nominal / 2.0 ** self.max_cuts

    def failed(self, t, reason):
        """Halve the step; stop once it would fall below dt_nominal / 2**max_cuts."""
        self.cuts += 1
        if 0.5 * self.dt < self.dt_min * (1 - 1e-12):
            raise SteppingError(
                f"load step at t = {t:.6g} did not converge with dt = {self.dt:.3g} = nominal/"
                f"2^{round(np.log2(self.dt_nominal / self.dt))} ({reason}); the smallest step allowed "
                f"is nominal/2^{self.max_cuts}: raise [solver] max_cuts (--restart then continues from the "
                f"last converged step) or change the mesh/steps")
        self.dt *= 0.5

    def succeeded(self, iterations):
        self.cuts = 0
        if iterations <= self.easy_iterations:
            self.dt = min(self.dt * self.grow, self.dt_nominal)

    def as_dict(self):
        return asdict(self)


def advance(t, t_end, control, solve, accept, reject, on_failure=None):
    """Take one accepted step from time `t`; returns (t_new, dt, iterations, norms, cuts).

    Retries with halved steps until `solve` converges; raises `SteppingError` when the step
    would fall below `control.dt_min`."""
    cuts = 0
    while True:
        dt = control.next_dt(t, t_end)
        ok, iterations, norms, reason = solve(t + dt, dt)
        if ok:
            accept()
            control.succeeded(iterations)
            return t + dt, dt, iterations, norms, cuts
        reject()
        if on_failure is not None:
            on_failure(t + dt, dt, iterations, reason)
        control.failed(t, reason)
        cuts += 1


class Checkpoint:
    """Checkpoint files in `folder`: ``rank{r}of{n}_step{k}.npz`` and ``checkpoint.json``.

    `save` is collective: every rank writes its arrays, then rank 0 writes the pointer, then
    older steps (and files of other rank counts) are removed.  `load` reads the pieces of
    every rank that wrote the checkpoint, so a restart may use another rank count."""

    def __init__(self, folder, comm):
        self.folder = Path(folder)
        self.comm = comm
        self.rank, self.size = (comm.rank, comm.size) if comm is not None else (0, 1)
        if self.rank == 0:
            self.folder.mkdir(parents=True, exist_ok=True)
        self._barrier()

    def _barrier(self):
        if self.comm is not None:
            self.comm.barrier()

    def _npz(self, step, rank=None, size=None):
        rank, size = (self.rank, self.size) if rank is None else (rank, size)
        return self.folder / f"rank{rank}of{size}_step{step}.npz"

    @property
    def pointer(self):
        return self.folder / "checkpoint.json"

    def save(self, step, meta, arrays):
        tmp = self._npz(step).with_suffix(".tmp.npz")
        np.savez(tmp, **arrays)
        os.replace(tmp, self._npz(step))
        self._barrier()
        if self.rank == 0:
            tmp = self.pointer.with_suffix(".tmp")
            tmp.write_text(json.dumps({"step": step, "ranks": self.size, **meta}, indent=1))
            os.replace(tmp, self.pointer)
        self._barrier()
        stale = [p for p in self.folder.glob(f"rank{self.rank}of{self.size}_step*.npz")
                 if p.name != self._npz(step).name]
        if self.rank == 0:       # pieces written by another rank count before a restart
            stale += [p for p in self.folder.glob("rank*_step*.npz") if f"of{self.size}_" not in p.name]
        for old in stale:
            old.unlink(missing_ok=True)

    def exists(self):
        return self.pointer.exists()

    def load(self):
        """(meta dict, arrays dict) of the last complete checkpoint: the arrays of all the ranks
        that wrote it concatenated along their first axis, in rank order (scalars of rank 0)."""
        meta = json.loads(self.pointer.read_text())
        paths = [self._npz(meta["step"], r, meta["ranks"]) for r in range(meta["ranks"])]
        for path in paths:
            if not path.exists():
                raise SteppingError(f"checkpoint in {self.folder} is incomplete: {path.name} is missing")
        return meta, load_pieces(paths)


def load_pieces(paths):
    """The arrays of the ``.npz`` files `paths` (one per rank) concatenated along their first
    axis in that order; 0-d arrays (scalars) from the first file."""
    pieces = []
    for path in paths:
        with np.load(path) as data:
            pieces.append({k: data[k] for k in data.files})
    return {k: np.concatenate([p[k] for p in pieces]) if v.ndim else v for k, v in pieces[0].items()}


def truncate_csv(path, column, last):
    """Keep the header and the complete rows whose `column` value is <= `last` (restart of a
    CSV log after a kill)."""
    path = Path(path)
    if not path.exists():
        return
    lines = path.read_text().splitlines(keepends=True)
    if not lines:
        return
    names = lines[0].rstrip("\n").split(",")
    k = names.index(column)
    # a row cut short by the kill has fewer fields (or no newline): drop it
    keep = [lines[0]] + [ln for ln in lines[1:] if ln.endswith("\n") and len(ln.split(",")) == len(names)
                         and int(float(ln.split(",")[k])) <= last]
    path.write_text("".join(keep))
