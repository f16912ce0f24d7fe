"""`bench plane-strain` on a coarse mesh: its split of a Newton iteration adds up.

The parts (constitutive update, assembly, solve) are timed inside each step; the solve's split
into factorisation and triangular solves comes from PETSc's event log.  The event split must be
a part of the solve it splits (a log started too early — e.g. one counting the warm-up step —
made it larger), the symbolic factorisation must not be repeated in the measured steps, and one
numeric factorisation and one triangular solve run per Newton iteration."""
import re
import subprocess
import sys

import pytest


def seconds(text, label):
    m = re.search(rf"^\s+{label}\s+([0-9.]+) s/iteration .*?(?:(\d+) calls)?\)$", text, re.M)
    assert m, f"no line {label!r} in\n{text}"
    return float(m.group(1)), int(m.group(2) or -1)


@pytest.fixture(scope="module")
def bench_output():
    cmd = [sys.executable, "-m", "fenics_granular", "bench", "plane-strain", "--mesh-size", "8", "--steps", "3"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_the_solve_split_is_part_of_the_solve(bench_output):
    solve, _ = seconds(bench_output, "solve")
    factor, n_factor = seconds(bench_output, "factorisation")
    tri, n_tri = seconds(bench_output, "triangular solve")
    _, n_symbolic = seconds(bench_output, "symbolic factor.")
    its = int(re.search(r"Newton: \d+ steps, (\d+) iterations", bench_output).group(1))
    assert 0 < factor + tri <= solve
    assert n_symbolic == 0
    assert n_factor == n_tri == its


def share(text, label):
    """The printed percentage of the step wall time of part `label`."""
    m = re.search(rf"^\s+{label}\s+[0-9.]+ s/iteration\s+\(\s*([0-9.]+) %", text, re.M)
    assert m, f"no line {label!r} in\n{text}"
    return float(m.group(1))


def test_the_parts_add_up_to_the_iteration(bench_output):
    # the shares (0.1 % resolution), not the s/iteration values: at 8 mm an iteration takes
    # ~7 ms and the four printed 1e-4 s roundings alone could reach 2 %
    parts = sum(share(bench_output, k) for k in ("constitutive", "assembly", "solve"))
    assert parts == pytest.approx(100.0, rel=0.02)


def test_memory_is_reported(bench_output):
    mb = re.search(r"peak resident memory per rank: ([0-9]+) MB", bench_output)
    assert mb and int(mb.group(1)) > 50
