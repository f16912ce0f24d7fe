"""Every narrated demo (a percent-format script with markdown cells in demos/) runs as it
stands, serially and on two ranks, from a scratch folder, and checks its own answer (each ends
with assertions against a closed form or a reference)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEMOS = sorted(p for p in (ROOT / "demos").glob("*.py")
               if "# %% [markdown]" in p.read_text())
pytestmark = [pytest.mark.dolfinx, pytest.mark.mpi]


def test_there_are_demos():
    names = {"material_point", "compression_api", "snap_back", "thick_cylinder"}
    assert {p.stem for p in DEMOS} >= names


def test_demos_import_the_package_as_a_user_would():
    """No sys.path edits: a demo reads like a script of your own."""
    for demo in sorted((ROOT / "demos").glob("*.py")):
        text = demo.read_text()
        assert "sys.path" not in text and "noqa: E402" not in text, demo.name


@pytest.mark.parametrize("ranks", [1, 2])
@pytest.mark.parametrize("demo", DEMOS, ids=lambda p: p.stem)
def test_demo_runs(demo, ranks, tmp_path):
    cmd = [sys.executable, str(demo)]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks)] + cmd
    # as a user's script: the package from the source tree by PYTHONPATH (conftest sets it, as
    # `make demo` does)
    proc = subprocess.run(["timeout", "300"] + cmd, cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert proc.stdout.strip(), "a demo narrates what it does"
    assert "Traceback" not in proc.stderr
