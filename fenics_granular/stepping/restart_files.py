"""Restart files of a run: its checkpoint files and the restart of its CSV logs: `Checkpoint`,
`load_pieces`, `truncate_csv`.

`Checkpoint` writes one ``.npz`` per rank plus a JSON pointer (written last; every file
atomically, see `files.write_atomic`): a run killed at any moment restarts from the last
complete checkpoint, on any rank count (`load_last` returns all ranks' rows;
`fem.restart_rows.restore_rows` matches them by position).  `meta()` reads the pointer alone, so a
restart can check what it restarts before it builds anything.
"""
from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from .. import files
from .step_size import SteppingError


class Checkpoint:
    """Checkpoint files in `folder`: ``rank{r}of{n}_step{k}.npz`` and ``checkpoint.json``.

    `save_step` is collective: every rank writes its arrays, then rank 0 writes the pointer,
    then older steps (and files of other rank counts) are removed.  `load_last` reads the
    pieces of every rank that wrote the checkpoint, so a restart may use another rank count."""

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

    def save_step(self, step, meta, arrays):
        """Write this rank's `arrays` of step `step` and (rank 0) the pointer with `meta`."""
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        files.write_atomic(self._npz(step), buf.getvalue())
        self._barrier()
        if self.rank == 0:
            pointer = {"step": step, "ranks": self.size, **meta}
            files.write_atomic(self.pointer, json.dumps(pointer, indent=1))
        self._barrier()
        stale = [p for p in self.folder.glob(f"rank{self.rank}of{self.size}_step*.npz")
                 if p.name != self._npz(step).name]
        if self.rank == 0:       # pieces written by another rank count before a restart
            stale += [p for p in self.folder.glob("rank*_step*.npz")
                      if f"of{self.size}_" not in p.name]
        for old in stale:
            old.unlink(missing_ok=True)

    def exists(self):
        return self.pointer.exists()

    def clear(self):
        """Remove the checkpoint (pointer first: a kill midway leaves no checkpoint) and the
        temp files of interrupted writes (rank 0 only, before a fresh start)."""
        self.pointer.unlink(missing_ok=True)
        for f in self.folder.glob("rank*_step*.npz"):
            f.unlink(missing_ok=True)
        files.remove_temporaries(self.folder)

    def meta(self):
        """The pointer's dict (step, ranks and the run's meta) of the last complete checkpoint."""
        return read_meta(self.folder)

    def load_last(self):
        """(meta dict, arrays dict) of the last complete checkpoint: the arrays of all the ranks
        that wrote it concatenated along their first axis, in rank order (scalars of rank 0)."""
        meta = self.meta()
        paths = [self._npz(meta["step"], r, meta["ranks"]) for r in range(meta["ranks"])]
        for path in paths:
            if not path.exists():
                raise SteppingError(f"checkpoint in {self.folder} is incomplete: {path.name} "
                                    "is missing")
        return meta, load_pieces(paths)


def read_meta(folder):
    """The pointer's dict of the checkpoint in `folder` (no collective, no writes)."""
    pointer = Path(folder) / "checkpoint.json"
    try:
        return json.loads(pointer.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise SteppingError(f"checkpoint {pointer} cannot be read: {exc}") from None


def load_pieces(paths):
    """The arrays of the ``.npz`` files `paths` (one per rank) concatenated along their first
    axis in that order; 0-d arrays (scalars) from the first file."""
    pieces = []
    for path in paths:
        with np.load(path) as data:
            pieces.append({k: data[k] for k in data.files})
    return {k: np.concatenate([p[k] for p in pieces]) if v.ndim else v
            for k, v in pieces[0].items()}


def truncate_csv(path, column, last):
    """Keep the header and the complete rows whose `column` value is <= `last` (restart of a
    CSV log after a kill)."""
    path = Path(path)
    if not path.exists():
        return
    with path.open(newline="", encoding="utf-8") as f:       # keep the writer's \r\n
        lines = f.read().splitlines(keepends=True)
    if not lines:
        return
    names = lines[0].rstrip("\r\n").split(",")
    k = names.index(column)
    # a row cut short by the kill has fewer fields (or no newline): drop it
    keep = [lines[0]] + [ln for ln in lines[1:]
                         if ln.endswith("\n") and len(ln.split(",")) == len(names)
                         and int(float(ln.split(",")[k])) <= last]
    files.write_atomic(path, "".join(keep))
