"""Under load: runs started at once on a cold JIT cache — three serial runs and one on two ranks,
five processes on the machine's two cores, every form compiled by whichever process gets there
first into one shared, empty $XDG_CACHE_HOME — all finish with identical results (the serial
ones bit for bit, the two-rank one to 1e-9), and two runs into one folder never mix: the second
is refused while the first holds it."""
import os
import subprocess
import time

import pytest

from plane_strain_runs import ROOT, SHORT, TIMEOUT, command, run, same_history

pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def test_concurrent_runs_on_a_cold_jit_cache_agree(tmp_path):
    cache = tmp_path / "cache"
    cache.mkdir()
    env = {**os.environ, "XDG_CACHE_HOME": str(cache)}
    ranks = {"serial0": 1, "serial1": 1, "serial2": 1, "two": 2}
    procs = {name: subprocess.Popen(command(tmp_path / name, "--scene", SHORT, ranks=r), cwd=ROOT, env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for name, r in ranks.items()}
    logs = {name: p.communicate(timeout=TIMEOUT)[0] for name, p in procs.items()}
    for name, p in procs.items():
        assert p.returncode == 0, f"{name}: exit {p.returncode}\n{logs[name][-3000:]}"
    assert any(cache.rglob("*.so")), "the runs compiled nothing into the shared cache"
    ref = (tmp_path / "serial0" / "history.csv").read_bytes()
    for name in ("serial1", "serial2"):
        assert (tmp_path / name / "history.csv").read_bytes() == ref, name
        assert (tmp_path / name / "newton.csv").read_bytes() == (tmp_path / "serial0" / "newton.csv").read_bytes()
    same_history(tmp_path / "serial0" / "history.csv", tmp_path / "two" / "history.csv", 1e-9)


def test_a_second_run_into_a_busy_folder_is_refused(tmp_path):
    """A long run (400 steps) holds its folder: a second run into it is refused (exit 2) and
    writes nothing there; once the first is SIGKILLed the kernel frees the folder."""
    from fenics_granular.studies.runs import scene_variant

    out, long = tmp_path / "busy", scene_variant(tmp_path / "long.toml", base=SHORT, loading={"steps": 400})
    first = subprocess.Popen(command(out, "--scene", long), cwd=ROOT, env=dict(os.environ),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    t0 = time.time()
    hist = out / "history.csv"
    while not hist.exists() or hist.stat().st_size < 3000:      # a few steps in: it holds the folder
        assert time.time() - t0 < TIMEOUT and first.poll() is None
        time.sleep(0.05)
    before = (out / "history.csv").read_bytes()
    proc = run(out, "--scene", SHORT, expect=2)
    assert f"--out {out} is in use by another run (process {first.pid} holds its .lock)" in proc.stderr
    assert (out / "history.csv").read_bytes()[: len(before)] == before
    assert first.poll() is None, "the first run ended before the second was refused"
    os.killpg(first.pid, 9)
    first.wait(timeout=60)
    run(out, "--scene", SHORT)                       # a fresh run: the folder is free again
