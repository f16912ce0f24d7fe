"""A short plane-strain run stopped on 2 ranks and restarted on 1 (and vice versa) gives the
1-rank history (mpirun, dolfinx)."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.tables import read_csv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
SCENE = ROOT / "fenics_granular" / "scenes" / "plane_strain"


def _plane_strain(out, scene, ranks=1, restart=False, stop_after=None):
    cmd = [sys.executable, str(ROOT / "demos" / "plane_strain.py")]
    if stop_after is not None:
        cmd = [sys.executable, str(HERE / "stop_after_checkpoint.py"), str(stop_after)]
    cmd += ["--out", str(out), "--scene", str(scene), "--mesh-size", "8"] + ["--restart"] * restart
    if ranks > 1:
        cmd = ["timeout", "120", "mpirun", "-n", str(ranks)] + cmd
    # env explicitly: see tests/scenes/plane_strain/test_plane_strain_scene.py::_run
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=150, cwd=ROOT, env=dict(os.environ))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return read_csv(Path(out) / "history.csv"), proc.stdout


@pytest.mark.mpi
@pytest.mark.dolfinx
def test_restart_on_another_rank_count_gives_the_one_rank_history(tmp_path):
    """8 mm, 1 % axial strain in 8 steps (plastic from step 3): stopped after step 4 on 2 ranks
    and restarted on 1, and stopped on 1 and restarted on 2, both end with the history of an
    uninterrupted 1-rank run to 1e-8 of each column's scale."""
    text = (SCENE / "plane_strain.toml").read_text()
    table = SCENE / "dilation_mooney.csv"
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
