"""The plane-strain scene end to end on a coarse mesh (h = 8 mm, P2): a band nucleates at the
acoustic-tensor angle, μ̄ rises inside it only with the rate-dependent model, Newton stays
fast, a killed run restarts to the same history, and two ranks give the one-rank history."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.tables import read_csv

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / "demos" / "plane_strain.py"
pytestmark = [pytest.mark.dolfinx]
H_MM = "8"


def _cmd(out, model, ranks=None, restart=False, extra=()):
    cmd = [sys.executable, str(DEMO), "--out", str(out), "--mesh-size", H_MM, "--model", model, "--quiet",
           *extra]
    if restart:
        cmd.append("--restart")
    if ranks:
        cmd = ["timeout", "300", "mpirun", "-n", str(ranks)] + cmd
    return cmd


def _run(out, model, ranks=None, restart=False, extra=()):
    # env=os.environ explicitly: with env=None the child inherits the C environment, where this
    # process's own MPI (initialised by earlier in-process dolfinx tests) left singleton
    # variables that make a child `mpirun` exit 1 without a word
    proc = subprocess.run(_cmd(out, model, ranks, restart, extra), capture_output=True, text=True,
                          timeout=320, cwd=ROOT, env=dict(os.environ))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return json.loads((Path(out) / "summary.json").read_text())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("plane_strain")
    return {m: (_run(base / m, m), base / m) for m in ("rate-dependent", "rate-independent")}


@pytest.mark.parametrize("model", ["rate-dependent", "rate-independent"])
def test_band_nucleates_at_the_acoustic_angle(runs, model):
    """The band as it nucleates — the rays of raised shear rate around the weak disc at the
    acoustic onset step (first det A <= 0) — lies within 5° of the acoustic-tensor angle of the
    consistent tangent of the band's Gauss points at onset, and onset precedes the measured
    localization (a band needs loss of ellipticity).  The band at the end is a fitted straight
    segment of a band that may curve (on fine meshes into the platens' diamond, 63°, README):
    only a range is asserted for it."""
    s, _ = runs[model]
    assert s["localized"]
    assert s["acoustic_onset_axial_strain"] <= s["localization_axial_strain"]
    assert len(s["band_onset_rays"]) == 2          # up and down from the disc on the left side
    assert abs(s["band_angle_at_onset_deg"] - s["acoustic_band_angle_deg"]) < 5.0
    assert 40.0 < s["band_angle_deg"] < 70.0


def test_free_band_of_the_40_mm_section_is_at_the_acoustic_angle(tmp_path):
    """On the 140 × 40 mm section the band runs from the weak disc to the opposite side without
    touching a platen, so only the material sets its angle: the fitted band lies within 5° of the
    acoustic-tensor angle at onset (1.2° on gmsh 4.11's mesh, 4.9° on gmsh 4.13's) (on the 80 mm wide sample the smooth-platen reflections close
    into a diamond whose corners pin the angle near atan(70/40) = 60.3° on fine meshes)."""
    s = _run(tmp_path / "n40", "rate-dependent", extra=("--scene", "plane_strain_140x40", "--mesh-size", "4"))
    assert s["localized"] and s["setup"]["width_m"] == pytest.approx(0.04)
    assert abs(s["band_angle_deg"] - s["acoustic_band_angle_deg"]) < 5.0
    assert abs(s["band_angle_at_onset_deg"] - s["acoustic_band_angle_deg"]) < 5.0
    dominant = max(s["band_segments"], key=lambda g: g["weight_fraction"])
    assert dominant["length"] >= 0.9 * 0.04 / np.cos(np.radians(dominant["acute_deg"]))   # side to side


def test_mu_bar_rises_in_the_band_only_when_rate_dependent(runs):
    rd, ri = runs["rate-dependent"][0], runs["rate-independent"][0]
    assert rd["localized"] and ri["localized"]
    jump_rd = rd["mu_bar_in_band_final"] - rd["mu_bar_out_band_final"]
    jump_ri = ri["mu_bar_in_band_final"] - ri["mu_bar_out_band_final"]
    assert jump_rd > 0.05                      # faster shearing in the band: higher residual friction
    assert abs(jump_ri) < 0.2 * jump_rd        # μ̄ = μ̄l + η ε̇s with the vanishing η only
    assert rd["residual_sigma1_sigma3"] > ri["residual_sigma1_sigma3"]   # paper Fig 15


def test_regularization_does_not_change_the_rate_independent_answer(runs, tmp_path):
    """Doubling the vanishing viscosity η moves the peak stress ratio by < 1 %, the onset of
    localization by < 0.2 % strain and the residual by < 6 % (on this coarse mesh the residual
    follows which reflection pattern the band picks: 0.1 % on gmsh 4.11's mesh, 5 % on 4.13's):
    the curve is that of the rate-independent model, not of the viscosity."""
    s1, _ = runs["rate-independent"]
    eta = s1["setup"]["regularization_eta"]
    assert eta > 0
    s2 = _run(tmp_path / "eta2", "rate-independent", extra=("--regularization-eta", str(2 * eta)))
    assert s2["peak_sigma1_sigma3"] == pytest.approx(s1["peak_sigma1_sigma3"], rel=0.01)
    assert s2["residual_sigma1_sigma3"] == pytest.approx(s1["residual_sigma1_sigma3"], rel=0.06)
    assert abs(s2["localization_axial_strain"] - s1["localization_axial_strain"]) <= 0.002


def test_newton_is_fast_and_quadratic(runs):
    for s, out in runs.values():
        assert s["mean_newton_iterations"] <= 6.0
        n = read_csv(out / "newton.csv")
        rates = []
        for step in np.unique(n["step"]):
            r = n["residual_norm"][n["step"] == step]
            e = r / r[0]
            if len(e) >= 3 and e[-2] < 1e-2:
                rates.append(np.log(e[-1]) / np.log(e[-2]))
        assert np.median(rates) > 1.6          # order ~2 in the last iteration


def _same(h1, h2, rtol):
    assert list(h1) == list(h2)
    for k in h1:
        a, b = h1[k], h2[k]
        assert a.shape == b.shape, k
        both = np.isfinite(a) & np.isfinite(b)
        assert np.array_equal(np.isfinite(a), np.isfinite(b)), k
        scale = np.abs(a[both]).max() if both.any() else 1.0
        assert np.abs(a[both] - b[both]).max() <= rtol * max(scale, 1e-300), k


def test_killed_run_restarts_to_the_same_history(runs, tmp_path):
    ref = read_csv(runs["rate-dependent"][1] / "history.csv")
    out = tmp_path / "killed"
    proc = subprocess.Popen(_cmd(out, "rate-dependent"), cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    hist = out / "history.csv"
    t0 = time.time()
    while time.time() - t0 < 200:
        if hist.exists() and hist.read_text().count("\n") > 120:     # past localization (~step 110)
            break
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (out / "checkpoint" / "checkpoint.json").exists()
    assert not (out / "summary.json").exists()
    _run(out, "rate-dependent", restart=True)
    _same(ref, read_csv(hist), 1e-9)


@pytest.mark.mpi
def test_two_ranks_give_the_one_rank_history(runs, tmp_path):
    s1, out1 = runs["rate-dependent"]
    s2 = _run(tmp_path / "two", "rate-dependent", ranks=2)
    assert (s1["ranks"], s2["ranks"]) == (1, 2)
    _same(read_csv(out1 / "history.csv"), read_csv(tmp_path / "two" / "history.csv"), 1e-8)
    for key in ("band_angle_deg", "band_angle_at_onset_deg", "acoustic_band_angle_deg"):
        assert s2[key] == pytest.approx(s1[key], abs=1e-6), key


def test_snap_back_is_traced_under_lateral_control(runs, tmp_path):
    """With max_cuts = 1 the rate-independent band's nucleation cannot be passed under axial
    control: snap_back = "stop" ends the run with the named stepping error; "lateral" hands over
    to lateral-expansion control, follows the band's softening, resumes axial control and ends on
    the reference curve (which got through by halving the step)."""
    from fenics_granular.studies.runs import scene_variant

    ref, _ = runs["rate-independent"]
    stop = scene_variant(tmp_path / "stop.toml", solver={"max_cuts": 1, "snap_back": "stop"})
    proc = subprocess.run(_cmd(tmp_path / "stopped", "rate-independent", extra=("--scene", str(stop))),
                          capture_output=True, text=True, timeout=320, cwd=ROOT, env=dict(os.environ))
    assert proc.returncode == 3 and "did not converge" in proc.stdout
    lateral = scene_variant(tmp_path / "lateral.toml", solver={"max_cuts": 1})
    s = _run(tmp_path / "lateral", "rate-independent", extra=("--scene", str(lateral)))
    h = read_csv(tmp_path / "lateral" / "history.csv")
    on = h["lateral_control"] == 1
    assert on.any() and h["lateral_control"][-1] == 0            # handed over, and back
    ea, ratio = h["axial_strain"], h["sigma1_sigma3"]
    # the band softens under lateral control; on gmsh 4.11's mesh the path snaps back there (the
    # platen rises from εa = 2.713 % to 2.648 % while σ1/σ3 falls 6.41 → 5.21), on 4.13's it turns
    # without reversing
    assert ratio[on][-1] < ratio[on].max() - 0.2
    assert ea[-1] == pytest.approx(0.085, rel=1e-9)
    for key in ("peak_sigma1_sigma3", "residual_sigma1_sigma3"):
        assert s[key] == pytest.approx(ref[key], rel=0.02)
    assert abs(s["band_angle_deg"] - ref["band_angle_deg"]) < 2.0
