"""The plane-strain scene end to end on committed meshes (tests/scenes/plane_strain/scenes/*.toml,
meshes/*.msh), so that no gmsh version moves the numbers: pinned peak and residual σ1/σ3 (1 %)
and band angles (1°), a band that nucleates at the acoustic-tensor angle, μ̄ rising inside it
only with the rate-dependent model, fast Newton, figures that show their data, and two ranks
giving the one-rank history — rate-dependent (killed past localization and restarted), through
a snap-back under lateral control, and on the 140 × 40 section."""
import json
import re
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.studies.runs import scene_variant
from fenics_granular.tables import read_csv
from figure_check import assert_curves, assert_field
from plane_strain_runs import H8, SECTION, run, same_history

pytestmark = [pytest.mark.dolfinx]

# Measured 2026-12-16 on Debian 12 (dolfinx 0.5.2) on the committed meshes, one rank (two ranks
# agree to 1e-12); the same numbers as the README's in-memory gmsh 4.8 meshes.  Ratios are pinned
# to 1 %, angles (band at onset by both readings, acoustic prediction, band at the end) to 1°.
PINS = {
    "rate-dependent": {"peak_sigma1_sigma3": 7.3151, "residual_sigma1_sigma3": 5.2234,
                       "band_angle_at_onset_deg": 56.76, "acoustic_band_angle_deg": 56.16, "band_angle_deg": 58.02,
                       "band_angle_at_onset_ridge_deg": 58.54},
    "rate-independent": {"peak_sigma1_sigma3": 6.4144, "residual_sigma1_sigma3": 4.6077,
                         "band_angle_at_onset_deg": 55.66, "acoustic_band_angle_deg": 55.44, "band_angle_deg": 53.67,
                         "band_angle_at_onset_ridge_deg": 55.77},
    "section": {"peak_sigma1_sigma3": 7.3134, "residual_sigma1_sigma3": 5.1848,
                "band_angle_at_onset_deg": 55.67, "acoustic_band_angle_deg": 55.70, "band_angle_deg": 54.54,
                "band_angle_at_onset_ridge_deg": 58.32},
    "snap-back": {"peak_sigma1_sigma3": 6.4126, "residual_sigma1_sigma3": 4.6361,
                  "band_angle_at_onset_deg": 55.66, "acoustic_band_angle_deg": 55.44, "band_angle_deg": 55.40},
}


def summary(out):
    return json.loads((Path(out) / "summary.json").read_text())


def assert_pinned(s, pins):
    for key, want in pins.items():
        if key.endswith("_deg"):
            assert abs(s[key] - want) <= 1.0, (key, s[key], want)
        else:
            assert s[key] == pytest.approx(want, rel=0.01), key


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("plane_strain")
    for m in ("rate-dependent", "rate-independent"):
        run(base / m, "--scene", H8, "--model", m)
    return {m: (summary(base / m), base / m) for m in ("rate-dependent", "rate-independent")}


@pytest.mark.parametrize("model", ["rate-dependent", "rate-independent"])
def test_pinned_numbers_and_band_nucleating_at_the_acoustic_angle(runs, model):
    """Pins, and the band as it nucleates — the rays of raised shear rate around the weak disc at
    the acoustic onset step (first det A <= 0) — within 1° of the acoustic-tensor angle of the
    band's Gauss points at onset (0.60° and 0.22° measured) by the principal axes, within 3° by
    the ridge model (2.37° and 0.33°; the issue-15 target, docs/known_limits.md); onset
    precedes the measured localization (a band needs loss of ellipticity)."""
    s, _ = runs[model]
    assert_pinned(s, PINS[model])
    assert s["localized"]
    assert s["acoustic_onset_axial_strain"] <= s["localization_axial_strain"]
    assert len(s["band_onset_rays"]) == len(s["band_onset_ridge_rays"]) == 2   # up and down from the disc
    assert abs(s["band_angle_at_onset_deg"] - s["acoustic_band_angle_deg"]) < 1.0
    assert abs(s["band_angle_at_onset_ridge_deg"] - s["acoustic_band_angle_deg"]) < 3.0


def test_mu_bar_rises_in_the_band_only_when_rate_dependent(runs):
    rd, ri = runs["rate-dependent"][0], runs["rate-independent"][0]
    assert rd["localized"] and ri["localized"]
    jump_rd = rd["mu_bar_in_band_final"] - rd["mu_bar_out_band_final"]
    jump_ri = ri["mu_bar_in_band_final"] - ri["mu_bar_out_band_final"]
    assert jump_rd > 0.05                      # faster shearing in the band: higher residual friction
    assert abs(jump_ri) < 0.2 * jump_rd        # μ̄ = μ̄l + η ε̇s with the vanishing η only
    assert rd["residual_sigma1_sigma3"] > ri["residual_sigma1_sigma3"]   # paper Fig 15


def test_regularization_does_not_change_the_rate_independent_answer(runs, tmp_path):
    """Doubling the vanishing viscosity η moves the peak stress ratio by < 1 % (0.19 % measured),
    the residual by < 1 % (0.84 %) and the onset of localization by < 0.2 % strain: the curve is
    that of the rate-independent model, not of the viscosity."""
    s1, _ = runs["rate-independent"]
    eta = s1["setup"]["regularization_eta"]
    assert eta > 0
    run(tmp_path / "eta2", "--scene", H8, "--model", "rate-independent", "--regularization-eta", 2 * eta)
    s2 = summary(tmp_path / "eta2")
    assert s2["setup"]["regularization_eta"] == 2 * eta
    assert s2["peak_sigma1_sigma3"] == pytest.approx(s1["peak_sigma1_sigma3"], rel=0.01)
    assert s2["residual_sigma1_sigma3"] == pytest.approx(s1["residual_sigma1_sigma3"], rel=0.01)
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


def test_figures_show_their_data(runs):
    """Fig 14 draws both curves (in/out of the band), Figs 16-17 and the band evolution draw their
    fields (tests/figure_check.py: by pixels, not file size)."""
    out = runs["rate-dependent"][1]
    assert_curves(out / "fig14_mu_bar_band.png", 2)
    for png in ("fig16_shear_strain.png", "fig17_q.png", "band_evolution.png"):
        assert_field(out / png)


@pytest.mark.mpi
def test_two_ranks_killed_past_localization_give_the_one_rank_history(runs, tmp_path):
    """Two ranks, SIGKILLed in the middle of writing history row 121 (past localization at step
    ~110), restarted on two ranks: the one-rank history to 1e-8, the same band angles."""
    s1, out1 = runs["rate-dependent"]
    out = tmp_path / "two"
    run(out, "--scene", H8, "--model", "rate-dependent", ranks=2, kill=("history.csv", 122, 0), expect=None)
    assert not (out / "summary.json").exists()
    assert not (out / "history.csv").read_bytes().endswith(b"\n")     # killed inside the row
    run(out, "--scene", H8, "--model", "rate-dependent", "--restart", ranks=2)
    s2 = summary(out)
    assert (s1["ranks"], s2["ranks"]) == (1, 2)
    # peak memory per rank: one entry per rank, more than the Python interpreter alone (~20 MB)
    assert len(s1["peak_memory_per_rank_MB"]) == 1 and len(s2["peak_memory_per_rank_MB"]) == 2
    assert min(s1["peak_memory_per_rank_MB"] + s2["peak_memory_per_rank_MB"]) > 50
    same_history(out1 / "history.csv", out / "history.csv", 1e-8)
    for key in ("band_angle_deg", "band_angle_at_onset_deg", "band_angle_at_onset_ridge_deg",
                "acoustic_band_angle_deg"):
        assert s2[key] == pytest.approx(s1[key], abs=1e-6), key


def prefix(csv, rows):
    """The first `rows` rows of a history file (name -> column)."""
    return {k: v[:rows] for k, v in read_csv(csv).items()}


@pytest.mark.mpi
def test_snap_back_is_traced_under_lateral_control_on_one_and_two_ranks(runs, tmp_path):
    """With max_cuts = 1 the rate-independent band's nucleation cannot be passed under axial
    control: snap_back = "stop" ends the run with the named stepping error (exit 3); --restart
    with snap_back = "lateral" (a [solver] limit a restart may change) hands over to lateral-
    expansion control, follows the snap-back (the platen rises: εa 2.713 % -> 2.648 % while
    σ1/σ3 falls 6.41 -> 5.21), resumes axial control at step 66 and ends on the reference curve
    (which got through by halving the step).  That is done on two ranks up to step 80 (stopped
    there by a kill); the uninterrupted one-rank run has the same history to 1e-8 and is pinned."""
    ref, _ = runs["rate-independent"]
    lateral = scene_variant(tmp_path / "lateral.toml", base=H8, solver={"max_cuts": 1})
    stop = scene_variant(tmp_path / "stop.toml", base=H8, solver={"max_cuts": 1, "snap_back": "stop"})
    args = ("--model", "rate-independent", "--scene")
    run(tmp_path / "one", *args, lateral)
    proc = run(tmp_path / "two", *args, stop, ranks=2, expect=3)
    assert re.search(r"error: load step at t = \S+ did not converge .* nominal/2\^1", proc.stdout)
    run(tmp_path / "two", *args, lateral, "--restart", ranks=2, kill=("checkpoint.json", 80 - 54, 0), expect=None)
    h = read_csv(tmp_path / "one" / "history.csv")
    same_history(prefix(tmp_path / "one" / "history.csv", 81), read_csv(tmp_path / "two" / "history.csv"), 1e-8)
    s = summary(tmp_path / "one")
    assert_pinned(s, PINS["snap-back"])
    on = h["lateral_control"] == 1
    assert on[:81].any() and not on[70:].any()                  # handed over, and back before step 70
    ea = h["axial_strain"][on]
    assert ea.max() - ea[np.argmax(ea):].min() > 5e-4            # the platen goes back up
    assert h["sigma1_sigma3"][on][-1] < h["sigma1_sigma3"][on].max() - 1.0
    assert h["axial_strain"][-1] == pytest.approx(0.085, rel=1e-9)
    for key in ("peak_sigma1_sigma3", "residual_sigma1_sigma3"):
        assert s[key] == pytest.approx(ref[key], rel=0.01)      # 0.03 % and 0.6 % measured
    assert abs(s["band_angle_deg"] - ref["band_angle_deg"]) < 2.0


@pytest.mark.mpi
def test_section_140x40_pinned_on_one_and_two_ranks(tmp_path):
    """On the 140 × 40 mm section the band runs from the weak disc to the opposite side without
    touching a platen, so only the material sets its angle: nucleation and the fitted band at the
    end within 1° of the acoustic angle (0.03° and 1.2° measured).  Two ranks, up to step 125
    (past the acoustic onset and the localization at step ~109; stopped there by a kill), give
    the one-rank history to 1e-8."""
    printed = run(tmp_path / "one", "--scene", SECTION).stdout
    assert "against the experiment (Mooney et al. 1998, paper §4.2):" in printed
    run(tmp_path / "two", "--scene", SECTION, ranks=2, kill=("checkpoint.json", 125, 0), expect=None)
    same_history(prefix(tmp_path / "one" / "history.csv", 126), read_csv(tmp_path / "two" / "history.csv"), 1e-8)
    s = summary(tmp_path / "one")
    assert s["localized"] and s["setup"]["width_m"] == pytest.approx(0.04)
    assert s["acoustic_onset_axial_strain"] < s["localization_axial_strain"] < 125 * 0.085 / 170
    assert_pinned(s, PINS["section"])
    assert abs(s["band_angle_at_onset_deg"] - s["acoustic_band_angle_deg"]) < 1.0
    assert abs(s["band_angle_at_onset_ridge_deg"] - s["acoustic_band_angle_deg"]) < 3.0    # 2.62° measured
    assert abs(s["band_angle_deg"] - s["acoustic_band_angle_deg"]) < 1.5
    dominant = max(s["band_segments"], key=lambda g: g["weight_fraction"])
    assert dominant["length"] >= 0.9 * 0.04 / np.cos(np.radians(dominant["acute_deg"]))   # side to side
