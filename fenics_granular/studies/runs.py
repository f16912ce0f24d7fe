"""Plane-strain runs for the studies: each one is the `plane-strain` subcommand in its own
process (under `mpirun -n N` when N > 1), so a study needs no MPI itself, a crash stays in
its run, and a finished run (its summary.json) is reused when a study is repeated."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from .. import files
from ..errors import ParameterError
from ..scenes.config import scene_path
from ..scenes.plane_strain.restart import differences
from ..scenes.plane_strain.setup import PlaneStrainSetup
from ..tables import read_csv

ROOT = Path(__file__).resolve().parents[2]


def scene_variant(path, base="plane_strain", **tables):
    """Write `base` with the given tables updated (e.g. material={"E": 4e10}) to `path`."""
    src = scene_path(base)
    with src.open("rb") as f:
        scene = tomllib.load(f)
    dil = scene.get("material", {}).get("dilatancy", {})
    if "file" in dil and not Path(dil["file"]).is_absolute():
        dil["file"] = str(src.parent / dil["file"])
    sample = scene.get("sample", {})
    if sample.get("mesh_file") and not Path(sample["mesh_file"]).is_absolute():
        sample["mesh_file"] = str((src.parent / sample["mesh_file"]).resolve())
    for name, values in tables.items():
        scene.setdefault(name, {}).update(values)
    Path(path).write_text(dump_toml(scene))
    return Path(path)


def dump_toml(scene):
    """Tables of scalars, lists and inline tables — all a scene file holds."""
    lines = []
    for name, table in scene.items():
        lines.append(f"[{name}]")
        lines += [f"{k} = {_value(v)}" for k, v in table.items()]
        lines.append("")
    return "\n".join(lines)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def run_folder(root, *, mesh_size, model, steps=None):
    """The folder of a study run under `root`: one per set-up (model, mesh size [mm], steps;
    None = the scene's) — the studies name their runs only through this."""
    return Path(root) / (f"{model}_h{mesh_size:g}" + ("" if steps is None else f"_steps{steps}"))


def run_plane_strain(out, *, scene="plane_strain", mesh_size=None, model=None, steps=None, ranks=1,
                     timeout=7200, reuse=True):
    """Run (or reuse) one plane-strain test in `out`; returns a dict with `ok`, `summary`,
    `history`, `wall_time_s` and, on failure, `reason` (the run's last error line).

    One runner at a time per folder (a lock on out/.study.lock: another runner of the same folder,
    in this process or another, waits and then reuses the result), and a folder holds one run:
    out/request.json records the resolved set-up (`PlaneStrainSetup.identity`), and a folder
    holding another set-up is refused by name."""
    out = Path(out)
    identity = PlaneStrainSetup.from_scene(scene, model,
                                           flags={"--mesh-size": mesh_size,
                                                  "--steps": steps}).identity()
    out.mkdir(parents=True, exist_ok=True)
    with files.locked(out / ".study.lock"):
        _claim(out, identity, reuse)
        return _run_or_reuse(out, scene, mesh_size, model, steps, ranks, timeout, reuse)


def _claim(out, identity, reuse):
    """Record this folder's set-up, or refuse one that holds another set-up's run."""
    request = out / "request.json"
    if reuse and request.exists():
        diff = differences(json.loads(request.read_text()), identity)
        if diff:
            shown = "; ".join(f"{k}: {a!r} there, {b!r} here" for k, a, b in diff[:4])
            raise ParameterError(f"study run folder {out} holds another run ({shown}); expected a "
                                 "folder of its own: delete it or choose another --out")
        return
    for stale in ("summary.json", "run.log"):      # results of whatever ran here before
        (out / stale).unlink(missing_ok=True)
    files.write_atomic(request, json.dumps(identity, indent=1))


def _run_or_reuse(out, scene, mesh_size, model, steps, ranks, timeout, reuse):
    done, log = out / "summary.json", out / "run.log"
    if reuse and done.exists():
        return _result(out, True, json.loads(done.read_text()).get("wall_time_s", float("nan")), "")
    if reuse and log.exists():   # a finished failure is a result too; delete the folder to retry
        return _result(out, False, float("nan"), (log.read_text().splitlines() or [""])[0])
    cmd = [sys.executable, "-m", "fenics_granular", "plane-strain", "--out", str(out), "--scene",
           str(scene), "--quiet"]
    for flag, v in (("--mesh-size", mesh_size), ("--model", model), ("--steps", steps)):
        if v is not None:
            cmd += [flag, str(v)]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks), "--oversubscribe"] + cmd
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return _result(out, False, time.perf_counter() - t0, f"timeout after {timeout} s")
    wall = time.perf_counter() - t0
    if p.returncode != 0 or not done.exists():
        reason = f"exit {p.returncode}: " + (_error_line(p.stdout + p.stderr) or "no error line")
        files.write_atomic(log, reason + "\n" + p.stdout + p.stderr)
        return _result(out, False, wall, reason)
    files.write_atomic(log, "ok\n" + p.stdout + p.stderr)
    return _result(out, True, wall, "")


def _error_line(text):
    """What ended a failed run: its named error line, else the last line of a traceback."""
    lines = text.splitlines()
    named = [ln.strip() for ln in lines if ln.startswith("fenics_granular plane-strain: error:")]
    if named:
        return named[-1]
    if "Traceback (most recent call last)" in text:
        return "traceback: " + next((ln.strip() for ln in reversed(lines) if ln.strip()), "")
    errors = [ln.strip() for ln in lines if "error" in ln.lower()]
    return errors[-1] if errors else ""


def _result(out, ok, wall, reason):
    hist = out / "history.csv"
    summary = json.loads((out / "summary.json").read_text()) if ok else None
    return {"ok": ok, "summary": summary, "history": read_csv(hist) if hist.exists() else None,
            "wall_time_s": wall, "reason": reason, "out": str(out)}
