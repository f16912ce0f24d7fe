"""The package installs into a --system-site-packages venv (Debian's stack stays Debian's)."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_pip_install_into_system_site_venv(tmp_path, monkeypatch):
    monkeypatch.delenv("PYTHONPATH", raising=False)     # the installed copy, not the source tree
    venv = tmp_path / "venv"
    r = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.fail(f"venv creation failed (python3-venv missing?): {r.stderr}")
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--no-build-isolation", "--no-deps",
           "--no-index", "--quiet", str(ROOT)]
    r = subprocess.run(pip, capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # from a folder without the source tree: the installed copy must be complete
    r = subprocess.run([str(venv / "bin" / "fenics-granular"), "--help"], capture_output=True, text=True,
                       cwd=tmp_path)
    assert r.returncode == 0 and "triaxial" in r.stdout, r.stderr
    assert r.stdout.startswith("usage: fenics-granular "), r.stdout[:200]     # the program run
    r = subprocess.run([str(venv / "bin" / "fenics-granular"), "--version"], capture_output=True,
                       text=True, cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.startswith("fenics-granular 0."), r.stdout
    # every packaged scene (and the dilation table) ships in the wheel, found by its name
    code = ("import fenics_granular, pathlib; p = pathlib.Path(fenics_granular.__file__);"
            "assert 'venv' in str(p), p;"
            "from fenics_granular.scenes.config import scene_path;"
            "names = ('plane_strain', 'plane_strain_140x40', 'triaxial', 'slope', 'calibrate_dem');"
            "assert all(str(scene_path(n)).startswith(str(p.parent)) for n in names), names;"
            "assert (p.parent / 'scenes' / 'plane_strain' / 'dilation_mooney.csv').exists()")
    r = subprocess.run([str(venv / "bin" / "python"), "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
