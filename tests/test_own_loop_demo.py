"""demos/own_loop_gradient.py, a user's own biaxial loop with the gradient law, checked on its
physics at a coarse mesh: on a uniform sample (no imperfection) the gradient law's platen
stress is the local law's at every step to 1e-10 and ε̄ = εs at every point (the homogeneous
identity of docs/internal_length.md), through yield and well into the plastic range; the first
step is the plane-strain elastic closed form E/(1 − ν²) Δεa; and the weak square does what an
imperfection must: it localizes the flow into a band and lowers the peak."""
import csv
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "demos" / "own_loop_gradient.py"
SCENE = ROOT / "fenics_granular/scenes/plane_strain/plane_strain_gradient.toml"
COARSE = ["--mesh-size", "10", "--axial-strain", "6", "--steps", "24"]
# Newton's tolerance sets how far two runs of the same path part: at the default 1e-10 the local
# law against itself at 1e-12 parts by 2.1e-10 of the peak stress (measured), so the identity
# runs solve to 1e-12 (the two laws then part by 1.3e-12) and are compared at 1e-10.
TIGHT = ["--", "-snes_rtol", "1e-12", "-snes_atol", "1e-12"]
pytestmark = pytest.mark.dolfinx


def run(tmp_path, *args, petsc=()):
    """Run the demo serially with `args`; its history (eps_a, sigma_a [Pa]) and summary."""
    out = tmp_path / "_".join(a.strip("-") for a in args)
    proc = subprocess.run(["timeout", "120", sys.executable, str(DEMO), *COARSE, *args,
                           "--out", str(out), *petsc], capture_output=True, text=True,
                          env=dict(os.environ), cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    with open(out / "history.csv") as f:
        rows = list(csv.DictReader(f))
    history = np.array([[float(r["eps_a"]), float(r["sigma_a_Pa"])] for r in rows])
    return history, json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def uniform(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("own_loop")
    return {law: run(tmp, "--imperfection", "none", "--law", law, petsc=TIGHT)
            for law in ("gradient", "local")}


def test_uniform_sample_gradient_law_is_the_local_law(uniform):
    (grad, s_grad), (local, _) = uniform["gradient"], uniform["local"]
    assert s_grad["max_eps_s"] > 0.02            # well past yield (and past β's peak, 0.0204)
    assert np.array_equal(grad[:, 0], local[:, 0])   # the same steps
    scale = np.abs(local[:, 1]).max()
    assert np.abs(grad[:, 1] - local[:, 1]).max() < 1e-10 * scale
    assert s_grad["max_abs_eps_bar_minus_eps_s"] < 1e-10 * s_grad["max_eps_s"]
    assert s_grad["band_area_fraction"] == 0.0       # uniform flow: no band


def test_first_step_is_the_elastic_closed_form(uniform):
    material = tomllib.loads(SCENE.read_text())["material"]
    E, nu = material["E"], material["nu"]
    history, _ = uniform["local"]
    (eps0, s0), (eps1, s1) = history[:2]
    assert eps0 == 0.0 and s0 == -210e3
    assert abs((s1 - s0) / (-E / (1 - nu**2) * eps1) - 1.0) < 1e-10


def test_weak_square_localizes_and_lowers_the_peak(uniform, tmp_path):
    _, flawed = run(tmp_path, "--imperfection", "weak-square")
    _, perfect = uniform["gradient"]
    assert 0.0 < flawed["band_area_fraction"] < 0.5
    assert flawed["peak_sigma1_sigma3"] < perfect["peak_sigma1_sigma3"]
