"""The idealized Fig 13 table is made by its generator, the dominant band's chord measure and
the lines comparing a run with the experiment (no dolfinx)."""
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from fenics_granular.material.evolution import TableDilatancy
from fenics_granular.scenes.plane_strain.dilation import mooney_table, table_text
from fenics_granular.scenes.plane_strain.report import against_experiment
from fenics_granular.scenes.plane_strain.tracking import chord_fraction

CSV = Path(__file__).resolve().parents[3] / "fenics_granular" / "scenes" / "plane_strain" / "dilation_mooney.csv"


def _header_values(text):
    m = re.search(r"peak psi = ([\d.]+) deg .* at eps_s = ([\d.]+);", text)
    decay = re.search(r"exp\(-\(eps_s - [\d.]+\)/([\d.]+)\)", text)
    return float(m.group(1)), float(m.group(2)), float(decay.group(1))


def test_shipped_table_is_the_generator_at_its_header_values():
    text = CSV.read_text()
    psi_peak, eps_peak, eps_decay = _header_values(text)
    assert text == table_text(psi_peak, eps_peak, eps_decay)
    # and its rows are the header's curve, evaluated here, to their printed digits (εs to
    # 5e-6, ψ to 5e-5 degrees)
    rows = [line.split(",") for line in text.splitlines() if line[:1].isdigit()]
    eps, psi = np.array(rows, dtype=float).T

    def curve(e):
        rise = psi_peak * np.sin(0.5 * np.pi * np.minimum(e / eps_peak, 1.0)) ** 2
        return np.where(e <= eps_peak, rise, psi_peak * np.exp(-(e - eps_peak) / eps_decay))

    a, b = curve(eps - 5e-6), curve(eps + 5e-6)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    inner = eps < 1.0                                         # ψ = 0 at εs = 1: critical state
    assert len(eps) > 20 and psi[~inner].tolist() == [0.0]
    assert np.all((psi[inner] >= lo[inner] - 5e-5) & (psi[inner] <= hi[inner] + 5e-5))


@pytest.mark.parametrize("eps_peak", [0.012, 0.015, 0.02])
def test_table_peaks_at_eps_peak_and_reaches_critical_state(eps_peak):
    eps, psi = mooney_table(9.5, eps_peak, 0.1)
    law = TableDilatancy.from_psi(eps, psi)
    fine = np.linspace(0.0, 1.2, 24001)
    beta, _ = law(fine)
    assert fine[np.argmax(beta)] == pytest.approx(eps_peak, abs=1e-4)
    assert beta.max() == pytest.approx(np.tan(np.radians(9.5)))
    assert beta[0] == 0.0 and beta[-1] == 0.0                     # β = 0 at εs = 0 and at critical state
    assert np.all(np.diff(psi[: np.argmax(psi) + 1]) > 0) and np.all(np.diff(psi[np.argmax(psi):]) < 0)


def test_chord_fraction_of_a_band_across_and_halfway():
    W, H = 0.08, 0.14
    incl = np.degrees(np.arctan2(H, W))
    diagonal = np.hypot(W, H)
    across = SimpleNamespace(inclination_deg=incl, center=(W / 2, H / 2), length=diagonal)
    assert chord_fraction(across, W, H) == pytest.approx(1.0)
    half = SimpleNamespace(inclination_deg=incl, center=(W / 4, H / 4), length=diagonal / 2)
    assert chord_fraction(half, W, H) == pytest.approx(0.5)
    # a horizontal segment at mid-height of the full width, then one leaning the other way
    flat = SimpleNamespace(inclination_deg=0.0, center=(W / 2, H / 2), length=W / 2)
    assert chord_fraction(flat, W, H) == pytest.approx(0.5)
    other = SimpleNamespace(inclination_deg=180.0 - incl, center=(W / 2, H / 2), length=diagonal)
    assert chord_fraction(other, W, H) == pytest.approx(1.0)


def test_a_run_is_compared_with_the_experiment_and_the_acoustic_angle():
    """The end of the scene's output: localization and the final band against the experiment's
    3 % and 63°, the nucleating band's two readings against the acoustic prediction, signed."""
    s = {"localized": True, "localization_axial_strain": 0.0296, "band_angle_deg": 54.43,
         "band_dominant_share": 0.976, "acoustic_band_angle_deg": 55.49,
         "band_angle_at_onset_ridge_deg": 56.55, "band_angle_at_onset_deg": 58.48}
    text = "\n".join(against_experiment(s))
    assert "2.96 %" in text and "(-0.04 %)" in text
    assert "54.4°" in text and "(-8.6°; dominant share 0.98)" in text
    assert "56.5° ridge (+1.1°), 58.5° principal axes (+3.0°) against the acoustic 55.5°" in text
    old = dict(s, band_angle_at_onset_ridge_deg=None)        # a summary from before the ridge reading
    assert "ridge" not in "\n".join(against_experiment(old))
    assert against_experiment({"localized": False}) == [
        "against the experiment (paper §4.2): no band localized in this run"]
