"""Adaptive stepping and checkpoint files with a fake solver (no dolfinx); then a short
plane-strain run stopped on 2 ranks and restarted on 1 (and vice versa) gives the 1-rank
history (mpirun, dolfinx)."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.scenes.stepping import Checkpoint, StepControl, SteppingError, advance, truncate_csv
from fenics_granular.tables import read_csv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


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


def test_bounded_cuts_stop_with_a_clear_error_and_nothing_accepted():
    s = FakeSolver(dt_ok=0.1 / 2**6)
    c = StepControl(0.1, max_cuts=5)
    with pytest.raises(SteppingError, match="max_cuts"):
        run(s, c)
    assert s.accepted == [] and s.rejected == 6


def test_checkpoint_roundtrip_and_pointer_last(tmp_path):
    ck = Checkpoint(tmp_path / "ck", None)
    assert not ck.exists()
    ck.save(3, {"time": 0.3}, {"u": np.arange(4.0)})
    ck.save(4, {"time": 0.4}, {"u": np.arange(4.0) + 1})
    meta, arrays = ck.load()
    assert meta["step"] == 4 and meta["time"] == 0.4 and np.array_equal(arrays["u"], np.arange(4.0) + 1)
    assert sorted(p.name for p in (tmp_path / "ck").glob("*.npz")) == ["rank0of1_step4.npz"]


def test_checkpoint_of_two_ranks_loads_on_one_and_is_then_replaced(tmp_path):
    folder = tmp_path / "ck"
    folder.mkdir()
    for r in (0, 1):
        np.savez(folder / f"rank{r}of2_step5.npz", u=np.full((r + 2, 2), r), dt=np.array(0.1))
    (folder / "checkpoint.json").write_text('{"step": 5, "ranks": 2, "time": 0.5}')
    ck = Checkpoint(folder, None)
    meta, arrays = ck.load()
    assert meta["ranks"] == 2 and arrays["dt"] == 0.1
    assert np.array_equal(arrays["u"], [[0, 0]] * 2 + [[1, 1]] * 3)     # rank 0's rows, then rank 1's
    ck.save(6, {"time": 0.6}, {"u": np.zeros((5, 2))})
    assert sorted(p.name for p in folder.glob("*.npz")) == ["rank0of1_step6.npz"]
    (folder / "rank0of1_step6.npz").unlink()
    with pytest.raises(SteppingError, match="incomplete: rank0of1_step6.npz"):
        ck.load()


def test_truncate_csv_keeps_rows_up_to_the_checkpoint(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("step,x\n0,1.0\n1,2.0\n2,3.0\n3,4.0\n1")     # last row cut by the kill
    truncate_csv(p, "step", 1)
    assert p.read_text() == "step,x\n0,1.0\n1,2.0\n"


def _plane_strain(out, scene, ranks=1, restart=False, stop_after=None):
    cmd = [sys.executable, str(ROOT / "demos" / "plane_strain.py")]
    if stop_after is not None:
        cmd = [sys.executable, str(HERE / "stop_after_checkpoint.py"), str(stop_after)]
    cmd += ["--out", str(out), "--scene", str(scene), "--mesh-size", "8"] + ["--restart"] * restart
    if ranks > 1:
        cmd = ["timeout", "120", "mpirun", "-n", str(ranks)] + cmd
    # env explicitly: see tests/scenes/test_plane_strain_scene.py::_run
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=150, cwd=ROOT, env=dict(os.environ))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return read_csv(Path(out) / "history.csv"), proc.stdout


@pytest.mark.mpi
@pytest.mark.dolfinx
def test_restart_on_another_rank_count_gives_the_one_rank_history(tmp_path):
    """8 mm, 1 % axial strain in 8 steps (plastic from step 3): stopped after step 4 on 2 ranks
    and restarted on 1, and stopped on 1 and restarted on 2, both end with the history of an
    uninterrupted 1-rank run to 1e-8 of each column's scale."""
    text = (ROOT / "fenics_granular" / "scenes" / "plane_strain.toml").read_text()
    table = ROOT / "fenics_granular" / "scenes" / "dilation_mooney.csv"
    edits = {'file = "dilation_mooney.csv"': f'file = "{table}"', "axial_strain = 0.085 ": "axial_strain = 0.01 ",
             "steps = 170 ": "steps = 8 ", "frames = 17 ": "frames = 1 "}
    for old, new in edits.items():
        assert old in text
        text = text.replace(old, new)
    scene = tmp_path / "short.toml"
    scene.write_text(text)
    ref, _ = _plane_strain(tmp_path / "ref", scene)
    assert len(ref["step"]) == 9 and ref["newton_iterations"][3:].min() >= 1      # plastic steps
    for first, second in ((2, 1), (1, 2)):
        out = tmp_path / f"{first}then{second}"
        part, _ = _plane_strain(out, scene, first, stop_after=4)
        assert list(part["step"]) == [0, 1, 2, 3, 4]
        hist, log = _plane_strain(out, scene, second, restart=True)
        assert "step    5 " in log and "step    4 " not in log         # continued, not rerun
        assert list(hist) == list(ref) and list(hist["step"]) == list(ref["step"])
        for k in ref:
            scale = max(np.abs(ref[k][np.isfinite(ref[k])]).max(initial=0.0), 1e-300)
            np.testing.assert_allclose(hist[k], ref[k], rtol=0, atol=1e-8 * scale, equal_nan=True, err_msg=k)
