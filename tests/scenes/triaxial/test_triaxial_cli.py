"""The triaxial subcommand writes its files and never loads dolfinx."""
import subprocess
import sys
from pathlib import Path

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
    assert h["volumetric_strain"][-1] > 0 and (h["stress_ratio"] > 0).all() and (h["p"] < 0).all()
    assert_curves(tmp_path / "triaxial.png", 2)                  # the curves of its panels, mu_bar and beta
    assert_curves(tmp_path / "fig8b_local_convergence.png", 5)   # five strain levels


def test_bad_parameter_is_a_named_error(tmp_path):
    scene = tmp_path / "bad.toml"
    scene.write_text('[material]\nE = -1.0\nnu = 0.2\nmu_l = 0.9\nmu_u = 1.6\nrate_star = 0.0085\n')
    r = run("triaxial", "--out", str(tmp_path), "--scene", str(scene))
    assert r.returncode == 2 and "E = -1.0" in r.stderr and "> 0" in r.stderr
