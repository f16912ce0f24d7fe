"""The triaxial subcommand writes its files and never loads dolfinx."""
import math
import subprocess
import sys
from pathlib import Path

import pytest

from fenics_granular.tables import read_csv
from figure_check import assert_curves

ROOT = Path(__file__).resolve().parents[3]
REQUIRED = ["time", "axial_strain", "shear_strain", "volumetric_strain", "p", "q", "stress_ratio",
            "mu_bar", "beta", "local_iterations"]


def run(*args):
    code = ("import sys, runpy; sys.argv = ['fenics_granular', *sys.argv[1:]];"
            "from fenics_granular.cli import main; rc = main(sys.argv[1:]);"
            "assert 'dolfinx' not in sys.modules and 'gmsh' not in sys.modules, 'heavy import';"
            "sys.exit(rc)")
    return subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True)


def test_help_lists_subcommands():
    r = run("--help")
    assert r.returncode == 0 and "triaxial" in r.stdout


def test_triaxial_run_writes_history_and_plots(tmp_path):
    r = run("triaxial", "--out", str(tmp_path), "--rate", "0.04", "--steps", "200")
    assert r.returncode == 0, r.stderr
    h = read_csv(tmp_path / "history.csv")
    assert set(REQUIRED) <= set(h)
    # the scene's calibration (§3.1) in closed form at the end of the run (εa = 0.5, β spent):
    # q/|p| − β = Eq 2.10 at ε̇s = the axial rate (measured 6.5e-6), εv = β* εs* e (Eq 2.9's
    # integral; measured −1.5e-3 on 200 steps, the tail past εs = 0.5 and the step)
    steady = 0.9 + (1.6 - 0.9) * 0.04 / (0.04 + 0.0085)
    assert h["stress_ratio"][-1] - h["beta"][-1] == pytest.approx(steady, rel=1e-4)
    assert h["eps_v"][-1] == pytest.approx(0.2 * 0.05 * math.e, rel=3e-3)
    assert_curves(tmp_path / "triaxial.png", 2)                  # the curves of its panels, mu_bar and beta
    assert_curves(tmp_path / "fig8b_local_convergence.png", 5)   # five strain levels


def test_bad_parameter_is_a_named_error(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('[material]\nE = -1.0\nnu = 0.2\nmu_l = 0.9\nmu_u = 1.6\nrate_star = 0.0085\n')
    r = run("triaxial", "--out", str(tmp_path), "--scene", str(scene))
    assert r.returncode == 2 and "E = -1.0" in r.stderr and "> 0" in r.stderr
