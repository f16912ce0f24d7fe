"""The study runner's plane-strain runs never share a folder: concurrent runners of one folder
take turns (the second reuses the first's result), a folder holding another set-up is refused,
and the studies' folder names differ wherever their set-ups do (no dolfinx: the run itself is
replaced by a stand-in that writes what a run writes)."""
import json
import threading
import time

import pytest

from fenics_granular.errors import ParameterError
from fenics_granular.studies import runs


class FakeRun:
    """Stands in for `subprocess.run` of the plane-strain CLI: counts the runs in each folder,
    notes overlaps, takes 0.5 s and writes summary.json and history.csv."""

    def __init__(self):
        self.calls, self.active, self.overlaps, self.lock = {}, set(), 0, threading.Lock()

    def __call__(self, cmd, **kw):
        out = cmd[cmd.index("--out") + 1]
        with self.lock:
            self.overlaps += out in self.active
            self.active.add(out)
            self.calls[out] = self.calls.get(out, 0) + 1
        time.sleep(0.5)
        (runs.Path(out) / "history.csv").write_text("step,sigma1_sigma3\n0,2.0\n")
        (runs.Path(out) / "summary.json").write_text(json.dumps({"wall_time_s": 0.5}))
        with self.lock:
            self.active.discard(out)
        return runs.subprocess.CompletedProcess(cmd, 0, "", "")


@pytest.fixture
def fake(monkeypatch):
    f = FakeRun()
    monkeypatch.setattr(runs.subprocess, "run", f)
    return f


def test_concurrent_runners_of_one_folder_take_turns(fake, tmp_path):
    results = []
    threads = [threading.Thread(target=lambda: results.append(
        runs.run_plane_strain(tmp_path / "r", mesh_size=16, model="rate-dependent"))) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert fake.calls == {str(tmp_path / "r"): 1} and fake.overlaps == 0
    assert [r["ok"] for r in results] == [True] * 3


def test_a_folder_holding_another_setup_is_refused(fake, tmp_path):
    runs.run_plane_strain(tmp_path / "r", mesh_size=16, model="rate-dependent")
    with pytest.raises(ParameterError, match=r"holds another run \(h: 0\.016 there, 0\.008 here\)"):
        runs.run_plane_strain(tmp_path / "r", mesh_size=8, model="rate-dependent")
    with pytest.raises(ParameterError, match=r"material\.model: 'rate-dependent' there, 'no-dilatancy' here"):
        runs.run_plane_strain(tmp_path / "r", mesh_size=16, model="no-dilatancy")
    assert fake.calls == {str(tmp_path / "r"): 1}


def test_parallel_runs_of_the_studies_use_folders_of_their_own(fake, tmp_path):
    """The refinement and cost studies' runs, started all at once in threads: each set-up gets
    its own folder (one run each); the runs both studies need (the same set-up) run once."""
    plan = [dict(mesh_size=h, model=m) for m in ("rate-dependent", "no-dilatancy") for h in (16, 8)]
    plan += [dict(mesh_size=16, model="rate-dependent", steps=n) for n in (20, 40)]
    folders = [runs.run_folder(tmp_path, **p) for p in plan]
    assert len(set(folders)) == len(plan)
    threads = [threading.Thread(target=runs.run_plane_strain, args=(f,), kwargs=p)
               for f, p in zip(folders + folders[:2], plan + plan[:2])]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(fake.calls.values()) == [1] * len(plan) and fake.overlaps == 0
