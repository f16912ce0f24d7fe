"""Adaptive stepping and checkpoint files with a fake solver (no dolfinx)."""
import numpy as np
import pytest

from fenics_granular.errors import ParameterError
from fenics_granular.stepping import Checkpoint, StepControl, SteppingError, advance, truncate_csv


class FakeSolver:
    """Converges only for steps <= dt_ok; records what was accepted."""

    def __init__(self, dt_ok):
        self.dt_ok, self.accepted, self.pending, self.rejected = dt_ok, [], None, 0

    def solve(self, t_new, dt):
        self.pending = (t_new, dt)
        ok = dt <= self.dt_ok
        return ok, 3 if ok else 25, [1.0, 1e-6, 1e-13] if ok else [1.0] * 25, "DIVERGED_MAX_IT"

    def accept(self):
        self.accepted.append(self.pending)

    def reject(self):
        self.rejected += 1


def run(solver, control, t_end=1.0):
    t = 0.0
    while t < t_end * (1 - 1e-12):
        t, *_ = advance(t, t_end, control, solver.solve, solver.accept, solver.reject)
    return t


def test_cut_back_then_grow_back_and_land_on_the_end():
    s = FakeSolver(dt_ok=0.03)
    c = StepControl(0.1, max_cuts=4, grow=1.5, easy_iterations=4)
    assert run(s, c) == pytest.approx(1.0, abs=1e-14)
    dts = [dt for _, dt in s.accepted]
    assert max(dts) <= 0.03 and s.rejected >= 2
    assert sum(dts) == pytest.approx(1.0, abs=1e-14)   # no gap, no overlap, exact end time


class HardPatch(FakeSolver):
    """Converges everywhere but for steps longer than dt_ok that end inside (0.3, 0.5]."""

    def solve(self, t_new, dt):
        self.pending = (t_new, dt)
        ok = dt <= self.dt_ok or not 0.3 < t_new <= 0.5
        return ok, 3 if ok else 25, [1.0, 1e-13], "DIVERGED_MAX_IT"


def test_after_a_cut_back_the_step_grows_back_by_the_grow_factor():
    """Past the hard patch every easy step is 1.5× the last one until it is nominal again."""
    s = HardPatch(dt_ok=0.03)
    run(s, StepControl(0.1, max_cuts=4, grow=1.5, easy_iterations=4), t_end=2.0)
    t, dts = np.array(s.accepted).T
    after = dts[t > 0.5 + 1e-12]
    grown = np.minimum(1.5 * after[:-1], 0.1)
    assert after[0] < 0.05 and after[-2] == pytest.approx(0.1, rel=1e-12)   # cut, then nominal
    np.testing.assert_allclose(after[1:-1], grown[:-1], rtol=1e-12)   # the last lands on t_end


def test_bounded_cuts_stop_with_a_clear_error_and_nothing_accepted():
    s = FakeSolver(dt_ok=0.1 / 2**6)
    c = StepControl(0.1, max_cuts=5)
    with pytest.raises(SteppingError, match="max_cuts"):
        run(s, c)
    assert s.accepted == [] and s.rejected == 6


def test_checkpoint_roundtrip_and_pointer_last(tmp_path):
    ck = Checkpoint(tmp_path / "ck", None)
    assert not ck.exists()
    ck.save_step(3, {"time": 0.3}, {"u": np.arange(4.0)})
    ck.save_step(4, {"time": 0.4}, {"u": np.arange(4.0) + 1})
    meta, arrays = ck.load_last()
    assert meta["step"] == 4 and meta["time"] == 0.4
    assert np.array_equal(arrays["u"], np.arange(4.0) + 1)
    assert sorted(p.name for p in (tmp_path / "ck").glob("*.npz")) == ["rank0of1_step4.npz"]


def test_checkpoint_of_two_ranks_loads_on_one_and_is_then_replaced(tmp_path):
    folder = tmp_path / "ck"
    folder.mkdir()
    for r in (0, 1):
        np.savez(folder / f"rank{r}of2_step5.npz", u=np.full((r + 2, 2), r), dt=np.array(0.1))
    (folder / "checkpoint.json").write_text('{"step": 5, "ranks": 2, "time": 0.5}')
    ck = Checkpoint(folder, None)
    meta, arrays = ck.load_last()
    assert meta["ranks"] == 2 and arrays["dt"] == 0.1
    # rank 0's rows, then rank 1's
    assert np.array_equal(arrays["u"], [[0, 0]] * 2 + [[1, 1]] * 3)
    ck.save_step(6, {"time": 0.6}, {"u": np.zeros((5, 2))})
    assert sorted(p.name for p in folder.glob("*.npz")) == ["rank0of1_step6.npz"]
    (folder / "rank0of1_step6.npz").unlink()
    with pytest.raises(SteppingError, match="incomplete: rank0of1_step6.npz"):
        ck.load_last()


def test_truncate_csv_keeps_rows_up_to_the_checkpoint(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("step,x\n0,1.0\n1,2.0\n2,3.0\n3,4.0\n1")     # last row cut by the kill
    truncate_csv(p, "step", 1)
    assert p.read_text() == "step,x\n0,1.0\n1,2.0\n"


@pytest.mark.parametrize("nominal", [0.0, -0.1, float("nan"), float("inf"), "0.1"])
def test_a_step_control_without_a_positive_nominal_step_is_refused_by_name(nominal):
    """dt_nominal = 0 had made next_dt return 0 and a user's `while t < t_end` loop spin."""
    with pytest.raises(ParameterError, match="^dt_nominal = .* is not allowed; expected a finite"):
        StepControl(nominal)
    assert StepControl(np.float64(0.1)).dt == 0.1
