"""mpirun -n 2 equals -n 1 to 1e-8 relative; the quadrature layout holds with ghost cells."""

import numpy as np
import pytest

from mpi_run import mpirun_json

pytestmark = [pytest.mark.mpi, pytest.mark.dolfinx]


def _run(n, out):
    return mpirun_json(n, "parallel_checks.py", out)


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


def test_implex_two_ranks_equal_one(tmp_path):
    """IMPL-EX's extrapolation takes the data ratio from global norms: the same path on any
    rank count (the β = 0.5 cylinder under varying increments)."""
    one, two = (mpirun_json(n, "implex_parallel.py", tmp_path / f"{n}.json") for n in (1, 2))
    assert (one["ranks"], two["ranks"]) == (1, 2) and one["failed"] == two["failed"] == 0
    assert one["mean_iterations"] == two["mean_iterations"]
    h1, h2 = np.array(one["history"]), np.array(two["history"])
    assert np.abs(h1 - h2).max() <= 1e-10 * np.abs(h1).max()
