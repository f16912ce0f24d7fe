"""Checkpoint files of a run and the restart of its CSV logs: `Checkpoint`, `load_pieces`,
`truncate_csv`.

`Checkpoint` writes one ``.npz`` per rank plus a JSON pointer (written last, atomically):
a run killed at any moment restarts from the last complete checkpoint, on any rank count
(`load` returns all ranks' rows; `fem.checkpoint.restore` matches them by position).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .step_control import SteppingError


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
