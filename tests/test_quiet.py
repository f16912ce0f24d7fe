"""A cold JIT cache prints no compiler lines: ffcx's form compilation logs every gcc command on
the root logger, which `fem.compat` filters; progress lines stay, `--quiet` drops them too."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.dolfinx


def test_cold_cache_run_prints_no_compiler_lines(tmp_path):
    env = dict(os.environ, XDG_CACHE_HOME=str(tmp_path / "cache"))
    cmd = [sys.executable, "-m", "fenics_granular", "plane-strain", "--out", str(tmp_path / "out"),
           "--mesh-size", "40", "--steps", "2"]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert any((tmp_path / "cache").rglob("*.so")), "the run did compile (the cache was cold)"
    text = proc.stdout + proc.stderr
    assert "gcc" not in text and "INFO" not in text and "running build_ext" not in text, text[:2000]
    assert "step    1" in proc.stdout                      # progress lines are kept
    quiet = subprocess.run(cmd + ["--quiet"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert quiet.returncode == 0 and "step    1" not in quiet.stdout
