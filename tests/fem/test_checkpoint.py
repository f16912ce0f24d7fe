"""Checkpoint rows are matched by position, so a restart does not depend on the partition."""
import numpy as np
import pytest

from fenics_granular.fem.restart_rows import match_rows
from fenics_granular.errors import ParameterError

from compression import build, run, sand, shuffled

pytestmark = [pytest.mark.dolfinx]


def test_match_rows_permuted_noisy_and_on_a_cell_boundary():
    rng = np.random.default_rng(1)
    # extent 1: tol 1e-9, cells 4e-9
    saved = np.vstack([[0.0, 0.0], [1.0, 1.0], rng.random((500, 2))])
    # x on a boundary of the unshifted grid, y on one of the half-shifted grid: the pair
    # shares a cell only on the grid shifted in x alone
    edge = np.array([0.25, 1e8 * 4e-9 - 2e-9])
    saved = np.vstack([saved, edge + 3e-10])
    perm = rng.permutation(len(saved))
    local = saved[perm] + 1e-15 * rng.standard_normal(saved.shape)
    local[perm == len(saved) - 1] = edge - 3e-10
    assert np.array_equal(match_rows(saved, local, "Gauss points"), perm)
    # a subset (one rank)
    assert np.array_equal(match_rows(saved, local[:7], "Gauss points"), perm[:7])


def test_match_rows_names_what_did_not_match():
    saved = np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5]])
    local = np.array([[0.0, 0.0], [0.5, 0.5 + 1e-6], [1.0, 1.0]])
    with pytest.raises(ParameterError,
                       match=r"1 of 3 local Gauss points have no saved point within 1e-09 m"):
        match_rows(saved, local, "Gauss points")
    with pytest.raises(ParameterError, match="saved displacement nodes lie within"):
        match_rows(np.vstack([saved, saved[2] + 1e-12]), local, "displacement nodes")


def test_restore_from_shuffled_rows_continues_exactly():
    """Rows in another order (as another partition would write them) restore the same step."""
    a = build(sand(), h=20e-3, weak=0.8)
    run(*a, 0.01, 5)
    saved = a[1].checkpoint()
    b = build(sand(), h=20e-3, weak=0.8)
    b[1].restore(shuffled(saved))
    assert np.array_equal(b[1].u.x.array, a[1].u.x.array)
    for p in (a, b):
        p[2].top.value = -0.012 * p[0].height
        assert p[1].solve(0.2).converged
        p[1].commit()
    scale = np.abs(a[1].state.stress).max()
    assert np.abs(b[1].state.stress - a[1].state.stress).max() <= 1e-10 * scale
