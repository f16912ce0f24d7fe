"""The gradient scene's two ellipticity checks, end to end through the CLI (16 mm, to 4 %).

The long-wave tangent (ε̄ following εs) is the local law's: its loss of ellipticity is the
bifurcation the scene reports as the acoustic onset, whatever g.  The tangent at fixed ε̄ is
the short-wave limit: it stays elliptic when g exceeds the cone's deficit and loses it when g
is below, and then the run warns (`RegularizationWarning`) at the step where it happened.
Measured (2026-12-25): onset at εa = 3.0 % for g = 2 and g = 32; with g = 2 the short waves
turn unstable at 3.4 % (det −3.8e-3), with g = 32 never.
"""
import json

import numpy as np
import pytest

from fenics_granular.studies.band_width import frame_widths
from fenics_granular.studies.runs import scene_variant
from fenics_granular.tables import read_csv

from plane_strain_runs import run

pytestmark = [pytest.mark.dolfinx]


def gradient_run(tmp_path, g):
    scene = scene_variant(tmp_path / f"g{g}.toml", base="plane_strain_gradient",
                          sample={"mesh_size_mm": 16.0},
                          loading={"axial_strain": 0.04, "steps": 20,
                                   "pseudo_duration": 18.823529411764707},
                          output={"frames": 1}, gradient={"g": g})
    out = tmp_path / f"out{g}"
    proc = run(out, "--scene", scene)
    summary = json.loads((out / "summary.json").read_text())
    return proc, summary, read_csv(out / "history.csv")


def test_a_weak_gradient_modulus_is_warned_where_short_waves_turn_unstable(tmp_path):
    proc, summary, history = gradient_run(tmp_path, 2.0)
    assert "RegularizationWarning" in proc.stderr and "g = 2" in proc.stderr
    loss = summary["short_wave_loss"]
    assert summary["short_wave_elliptic"] is False
    short = history["short_wave_det_min"]
    first = int(np.flatnonzero(short <= 0)[0])
    assert history["step"][first] == loss["step"]
    assert short[first] == pytest.approx(loss["det_min"], rel=1e-12)
    # the local law's bifurcation comes first: the field delays only the short waves' loss
    assert summary["acoustic_onset_axial_strain"] < loss["axial_strain"]


def test_a_gradient_modulus_above_the_deficit_keeps_short_waves_stable(tmp_path):
    proc, summary, history = gradient_run(tmp_path, 32.0)
    assert "RegularizationWarning" not in proc.stderr
    assert summary["short_wave_elliptic"] is True and summary["short_wave_loss"] is None
    assert (history["short_wave_det_min"][1:] > 0).all()
    # ... while the long-wave tangent (the local law's) loses ellipticity as before
    assert (history["det_min"][1:] <= 0).any()
    assert summary["acoustic_onset_axial_strain"] == pytest.approx(0.03, abs=1e-9)


def test_the_band_width_study_reads_the_runs_width_from_its_frames(tmp_path):
    """`study band-width`'s widths at given strains come from the XDMF frames, fitted as the
    scene fits its band (adaptively for the gradient law): at the last frame they are the
    summary's width (8 mm mesh, to 5 %: 16.6 mm, measured); a strain without a frame near it
    has none."""
    scene = scene_variant(tmp_path / "g8mm.toml", base="plane_strain_gradient",
                          sample={"mesh_size_mm": 8.0},
                          loading={"axial_strain": 0.05, "steps": 50,
                                   "pseudo_duration": 40.0 * 0.05 / 0.085},
                          output={"frames": 2})
    out = tmp_path / "out"
    run(out, "--scene", scene)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["localized"]
    widths = frame_widths(out, 0.008, True, strains=(0.025, 0.05, 0.0375))
    assert widths[0.05] == pytest.approx(summary["band_width_m"], rel=1e-12)
    assert np.isnan(widths[0.025]) and 0.0375 not in widths   # no band yet; no frame there
