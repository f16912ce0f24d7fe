"""The blocked return map against the outputs of the straightforward one (commit 2998208),
recorded in return_map_fixture.npz: elastic, cone and apex points, 4 and 6 components, the
three models and a dilatancy table, with and without a warm start, the bench's all-cone set
and points that do not converge."""
import importlib

import numpy as np
import pytest

from fenics_granular.material import return_map

from return_map_cases import CASES, FIELDS, FIXTURE, case, outputs  # tests/material is on sys.path

rm = importlib.import_module("fenics_granular.material.return_map")   # the module, not the function
RTOL = 1e-12
EXACT = ("regime", "iterations", "failed")


def relative_error(new, old):
    """max over points of |new − old| / max |old| of that point (its row, or its matrix)."""
    axes = tuple(range(1, old.ndim))
    scale = np.abs(old).max(axis=axes) if axes else np.abs(old)
    diff = np.abs(new - old).max(axis=axes) if axes else np.abs(new - old)
    return float(np.max(diff / np.maximum(scale, 1e-300)))


@pytest.fixture(scope="module")
def recorded():
    with np.load(FIXTURE) as data:
        return {key: data[key] for key in data.files}


@pytest.mark.parametrize("block", [None, 97], ids=["one-block", "blocks-of-97"])
@pytest.mark.parametrize("index", range(len(CASES)), ids=[c[0] for c in CASES])
def test_outputs_match_the_recorded_return_map(index, block, recorded, monkeypatch):
    """Blocks of 97 points: partial blocks, blocks with no cone point, residual histories of
    different lengths merged."""
    if block:
        monkeypatch.setattr(rm, "BLOCK", block)
    name = CASES[index][0]
    mat, st, strain, dt, keywords = case(index)
    new = outputs(return_map(mat, st, strain, dt, **keywords))
    for field in FIELDS + ("failed",):
        old = recorded[f"{name}/{field}"]
        assert new[field].shape == old.shape, field
        if field in EXACT:
            np.testing.assert_array_equal(new[field], old, err_msg=field)
        else:
            assert relative_error(new[field], old) <= RTOL, (field, relative_error(new[field], old))
    # relative residuals per iteration: large at the start, at round-off level at the end
    np.testing.assert_allclose(new["residuals"], recorded[f"{name}/residuals"], rtol=RTOL, atol=RTOL)


@pytest.mark.parametrize("index", [0, len(CASES) - 1], ids=[CASES[0][0], CASES[-1][0]])
def test_reused_buffer_and_no_tangent_give_the_same_update(index):
    mat, st, strain, dt, keywords = case(index)
    ref = return_map(mat, st, strain, dt, **keywords)
    ref.tangent
    earlier = return_map(mat, st, strain, 2 * dt)
    earlier.tangent
    again = return_map(mat, st, strain, dt, out=earlier, **keywords)
    lean = return_map(mat, st, strain, dt, tangent=False, **keywords)
    np.testing.assert_array_equal(again.tangent, ref.tangent)
    for field in FIELDS[:1] + FIELDS[2:]:
        np.testing.assert_array_equal(getattr(lean, field), getattr(ref, field), err_msg=field)
