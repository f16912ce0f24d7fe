"""What a checkpoint records about its run, the check that `--restart` continues that same run,
and the lock that keeps two runs out of one folder (standard library only).

Every checkpoint's JSON carries `record(setup)`: the setup's `identity()` (model, geometry,
mesh — its file's SHA-256 when a mesh file is used —, materials, loading, band, [solver] but
the keys of `schema.RESTART_FREE`, frames), its `describe()`, the scene file's path and
SHA-256 and the package version.  `check` refuses a restart whose identity differs, naming
every key that differs; the [solver] cut and step limits (max_cuts, max_steps_factor,
snap_back, checkpoint_every, petsc_options) may change between a run and its restart.
"""
from __future__ import annotations

import json

from ... import __version__, files
from ...errors import ParameterError
from ...stepping import SteppingError, read_meta
from .setup import file_sha256

SHOWN = 6          # differences named in a refusal


def record(setup):
    """The run's record for the checkpoint JSON (see the module docstring)."""
    return {"identity": setup.identity(), "describe": setup.describe(),
            "scene_file": setup.scene_path,
            "scene_sha256": file_sha256(setup.scene_path), "version": __version__}


def require_checkpoint(out, compare=False):
    """Refuse `--restart` into a folder without a checkpoint (of any of its runs, with
    `compare`): a mistyped --out would otherwise start afresh and cost the user the whole run."""
    pattern = "*/checkpoint/checkpoint.json" if compare else "checkpoint/checkpoint.json"
    if not any(out.glob(pattern)):
        raise ParameterError(f"--restart: {out} holds no checkpoint (no {out}/{pattern}); expected "
                             "the --out folder of an earlier run of this scene: check the folder's "
                             "name, or drop --restart to start afresh")


def check(setup, out):
    """True if `out` holds a checkpoint of this very run (restart from it), False if it holds
    none (start afresh); a checkpoint of another run is refused by name.  Reads only."""
    checkpoint = out / "checkpoint" / "checkpoint.json"
    if not checkpoint.exists():
        return False
    try:
        saved = read_meta(checkpoint.parent).get("run")
    except SteppingError as exc:
        raise ParameterError(f"--restart: {exc}") from None
    if saved is None:
        raise ParameterError(f"--restart: {checkpoint} records no scene (written by an older "
                             "version); expected a checkpoint of this run: start afresh without "
                             "--restart")
    diff = differences(saved["identity"], setup.identity())
    if diff:
        shown = "; ".join(f"{k}: {_short(a)} in the checkpoint, {_short(b)} now"
                          for k, a, b in diff[:SHOWN])
        more = f" (and {len(diff) - SHOWN} more)" if len(diff) > SHOWN else ""
        raise ParameterError(f"--restart: {checkpoint} was written by another run (scene "
                             f"{saved.get('scene_file')}): {shown}{more}; expected the same scene, "
                             "model, mesh and material (only [solver] max_cuts, max_steps_factor, "
                             "snap_back, checkpoint_every and petsc_options may change): start "
                             "afresh in another folder")
    return True


def differences(a, b, prefix=""):
    """[(dotted key, value in a, value in b)] where the JSON-like dicts `a` and `b` differ."""
    out = []
    for k in sorted(set(a) | set(b), key=str):
        x, y = a.get(k, "<missing>"), b.get(k, "<missing>")
        if isinstance(x, dict) and isinstance(y, dict):
            out += differences(x, y, f"{prefix}{k}.")
        elif x != y:
            out.append((f"{prefix}{k}", x, y))
    return out


def _short(v, width=40):
    text = json.dumps(v)
    return text if len(text) <= width else text[: width - 3] + "..."


class FolderLock:
    """An exclusive lock on `out/.lock` held by rank 0 until `release` (the kernel releases it
    when the process ends, even by SIGKILL)."""

    def __init__(self, fd):
        self.fd = fd

    def release(self):
        import os

        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def lock(out, comm):
    """Create `out` and take its lock, or refuse (all ranks) when another run holds it."""
    err, fd = None, None
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        fd = files.try_lock(out / ".lock")
        if fd is None:
            holder = (out / ".lock").read_text().strip() or "?"
            err = (f"--out {out} is in use by another run (process {holder} holds its .lock); "
                   "expected a folder of its own")
    err = comm.bcast(err, root=0)
    if err:
        raise ParameterError(err)
    return FolderLock(fd)
