"""`study one-path`: its comparison finds the row where two histories part (no dolfinx), and on
a coarse regularised scene whose mesh resolves ℓ the two 2-rank runs, side by side, and the
1-rank run take one path (read back from the runs' own files, not from the study's report)."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from fenics_granular.studies import one_path
from fenics_granular.studies.runs import ROOT, scene_variant
from fenics_granular.tables import read_csv


def history(rows=60, seed=0):
    """A history.csv as read_csv gives it: a rising then softening σ1/σ3 curve."""
    rng = np.random.default_rng(seed)
    ea = np.linspace(0.0, 0.085, rows)
    return {"step": np.arange(rows, dtype=float), "axial_strain": ea,
            "sigma1_sigma3": 2.0 + 5.0 * np.sin(np.pi * ea / 0.1) + 1e-3 * rng.random(rows),
            "newton_iterations": rng.integers(2, 6, rows).astype(float),
            "cuts": np.zeros(rows)}


def result(h, ok=True):
    return {"ok": ok, "history": h, "reason": "",
            "summary": {"band_width_m": 0.0124, "band_angle_deg": 50.0}}


def copy(h):
    return {k: v.copy() for k, v in h.items()}


def test_a_difference_of_1e6_at_one_row_is_found_at_that_row():
    a = history()
    b = copy(a)
    scale = np.abs(a["sigma1_sigma3"]).max()
    b["sigma1_sigma3"][37] += 1e-6 * scale
    c = one_path.compare(a, b)
    assert c["first_row"] == 37
    assert c["max_rel_diff"] == pytest.approx(1e-6, rel=1e-6)
    assert c["newton_equal"] and c["cuts_equal"]
    p = one_path.pair_row("np2_a", "np1", result(a), result(b))
    assert (p["first_step_above_tol"], p["agree"]) == (37, False)
    assert p["axial_strain_at_first"] == a["axial_strain"][37]
    verdict = one_path.verdict_line([{"ok": True, "run": "np2_a"}], [p])
    assert verdict.startswith("NOT ONE PATH: np2_a and np1 part at step 37 ")
    assert "largest difference 1e-06" in verdict


def test_below_the_tolerance_the_histories_agree_and_other_differences_count():
    a = history()
    b = copy(a)
    b["sigma1_sigma3"] *= 1 + 1e-10
    c = one_path.compare(a, b)
    assert c["first_row"] is None and 0 < c["max_rel_diff"] < 1e-9
    assert one_path.pair_row("a", "b", result(a), result(b))["agree"]
    b["newton_iterations"][12] += 1                 # same curve, another Newton count
    assert not one_path.pair_row("a", "b", result(a), result(b))["agree"]
    short = {k: v[:50] for k, v in a.items()}       # a run that stopped early parts there
    assert one_path.compare(a, short)["first_row"] == 50
    assert one_path.compare(a, short)["max_rel_diff"] < 1e-8       # over the rows both have
    assert one_path.pair_row("a", "b", result(a), result(short))["first_step_above_tol"] == 50
    nan = copy(a)
    nan["sigma1_sigma3"][5] = np.nan
    assert one_path.compare(a, nan)["first_row"] == 5
    assert not one_path.pair_row("a", "b", result(a), result(copy(a), ok=False))["agree"]


@pytest.mark.mpi
@pytest.mark.dolfinx
def test_a_resolved_coarse_gradient_scene_takes_one_path(tmp_path):
    """The gradient scene with ℓ = h = 16 mm (the mesh the docs ask for, h <= ℓ) to εa = 6 % in
    30 steps, past its peak: exit 0, the pair ran side by side, and the three runs' history.csv
    and newton.csv agree — σ1/σ3 to 1e-8 of its scale, the same Newton iterations step by step.
    A test of the study on a cheap well-posed problem (its band, ~10 ℓ, is wider than the
    sample: it softens without localizing); the 1 mm headline is the command in
    docs/studies.md, "One path"."""
    scene = scene_variant(tmp_path / "coarse.toml", base="plane_strain_gradient",
                          gradient={"length_mm": 16.0},
                          loading={"axial_strain": 0.06, "steps": 30}, output={"frames": 2},
                          solver={"checkpoint_every": 30})
    out = tmp_path / "study"
    p = subprocess.run([sys.executable, "-m", "fenics_granular", "study", "one-path", "--out",
                        str(out), "--scene", str(scene), "--mesh-size", "16"], cwd=ROOT,
                       capture_output=True, text=True, timeout=900,
                       env=dict(os.environ))    # not the C environment: plane_strain_runs.run
    assert p.returncode == 0, p.stdout + p.stderr
    runs = {label: out / "runs" / f"coarse_h16_{label}" for label in ("np2_a", "np2_b", "np1")}
    hist = {k: read_csv(f / "history.csv") for k, f in runs.items()}
    newton = {k: read_csv(f / "newton.csv") for k, f in runs.items()}
    ref = hist["np1"]["sigma1_sigma3"]
    assert ref.argmax() < len(ref) - 3 and ref[-1] < ref.max() - 0.1      # past the peak
    for k in ("np2_a", "np2_b"):
        assert np.abs(hist[k]["sigma1_sigma3"] - ref).max() <= 1e-8 * np.abs(ref).max()
        assert np.array_equal(newton[k]["step"], newton["np1"]["step"])
    table = read_csv(out / "one_path.csv")
    assert list(table["agree"]) == ["True"] * 3
    assert (table["max_rel_diff_sigma1_sigma3"] <= 1e-8).all()
    md = (out / "one_path.md").read_text()
    assert "**ONE PATH: the three runs agree to 1e-08 in sigma1/sigma3 over all 31 rows" in md
    both, wall_a, wall_b = map(float, re.search(
        r"ran side by side for (\d+) s of its (\d+) and (\d+) s", md).groups())
    assert both >= 0.5 * min(wall_a, wall_b)
