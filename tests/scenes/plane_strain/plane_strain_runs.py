"""Helpers of the plane-strain tests: the CLI in a subprocess (mpirun under `timeout`, or killed
inside a write by kill_inside.py), histories compared column by column, test scenes."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from fenics_granular.tables import read_csv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
SCENES = HERE / "scenes"
H8, SECTION, SHORT = SCENES / "ps80_h8.toml", SCENES / "ps40_h4.toml", SCENES / "ps80_h16_short.toml"
TIMEOUT = 600            # s per run: generous, the machine's two cores are shared


def command(out, *args, ranks=1, kill=None):
    """The plane-strain command line into `out`; `kill`: (file pattern, n-th write, rank) for
    kill_inside.py."""
    cmd = [sys.executable, str(ROOT / "demos" / "plane_strain.py")]
    if kill is not None:
        cmd = [sys.executable, str(HERE / "kill_inside.py"), kill[0], str(kill[1]), str(kill[2])]
    cmd += ["--out", str(out), "--quiet", *map(str, args)]
    if ranks > 1:
        cmd = ["timeout", str(TIMEOUT), "mpirun", "-n", str(ranks)] + cmd
    return cmd


def run(out, *args, ranks=1, kill=None, expect=0, env=None):
    """Run the CLI; returns the CompletedProcess after checking its exit status (`expect`; None:
    any non-zero status, as a killed run ends)."""
    # env explicitly: with env=None the child inherits the C environment, where this process's
    # own MPI (initialised by in-process dolfinx tests) left singleton variables that make a
    # child `mpirun` exit 1 without a word
    proc = subprocess.run(command(out, *args, ranks=ranks, kill=kill), capture_output=True, text=True,
                          timeout=TIMEOUT + 30, cwd=ROOT, env=dict(env or os.environ))
    ok = proc.returncode != 0 if expect is None else proc.returncode == expect
    assert ok, f"exit {proc.returncode}\n" + proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def same_history(ref, got, rtol):
    """Every column of CSV `got` equals `ref` to `rtol` of the column's largest |value| (NaN
    where NaN)."""
    a, b = (read_csv(p) if not isinstance(p, dict) else p for p in (ref, got))
    assert list(a) == list(b)
    for k in a:
        assert a[k].shape == b[k].shape, (k, a[k].shape, b[k].shape)
        assert np.array_equal(np.isfinite(a[k]), np.isfinite(b[k])), k
        both = np.isfinite(a[k])
        scale = max(np.abs(a[k][both]).max(initial=0.0), 1e-300)
        assert np.abs(a[k][both] - b[k][both]).max(initial=0.0) <= rtol * scale, k
