"""mpirun -n 2 equals -n 1 to 1e-8 relative; the quadrature layout holds with ghost cells."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
pytestmark = [pytest.mark.mpi, pytest.mark.dolfinx]


def _run(n, out):
    cmd = ["timeout", "120", "mpirun", "-n", str(n), sys.executable, str(HERE / "parallel_checks.py"), str(out)]
    env = dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return json.loads(Path(out).read_text())


def test_two_ranks_equal_one(tmp_path):
    one, two = _run(1, tmp_path / "one.json"), _run(2, tmp_path / "two.json")
    assert (one["ranks"], two["ranks"]) == (1, 2)
    # the same Newton path: the predictor's data (ghosted vectors) must not depend on the ranks
    assert one["predictors"] == two["predictors"] and one["iterations"] == two["iterations"]
    assert one["predictors"][1:] == ["extrapolate"] * (len(one["predictors"]) - 1)
    for run in (one, two):          # ghost entries cleared before each assembly of the loads
        assert np.ptp(run["load_norms"]) <= 1e-12 * run["load_norms"][0], run["load_norms"]
    assert two["load_norms"][0] == pytest.approx(one["load_norms"][0], rel=1e-12)
    r1, r2 = np.array(one["reactions"]), np.array(two["reactions"])
    assert np.abs(r1 - r2).max() <= 1e-8 * np.abs(r1).max()
    c1, c2 = np.array(one["cells"]), np.array(two["cells"])
    assert c1.shape == c2.shape
    assert np.abs(c1[:, :2] - c2[:, :2]).max() <= 1e-12          # the same cells, same order
    for col in range(2, c1.shape[1]):
        assert np.abs(c1[:, col] - c2[:, col]).max() <= 1e-8 * np.abs(c1[:, col]).max()
    # the check is not trivial: a plastic, heterogeneous state
    assert one["plastic_fraction"] > 0.5
    assert np.ptp(c1[:, 4]) > 0.1 * np.abs(c1[:, 4]).max()
