"""Scene files of the plane-strain test: values, refusals, time scales, regularization (no dolfinx)."""
import warnings
from pathlib import Path

import numpy as np
import pytest

from fenics_granular.scenes.plane_strain.setup import PlaneStrainSetup, regularized

SCENES = Path(__file__).resolve().parents[3] / "fenics_granular" / "scenes" / "plane_strain"


def test_default_scene_values_and_plane_strain_bound():
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # the shipped table stays inside the bound
        s = PlaneStrainSetup.from_scene("plane_strain")
    assert (s.width, s.height, s.sigma_a, s.sigma_r, s.sigma_zz) == (0.08, 0.14, -210e3, -105e3, -105e3)
    assert (s.material.E, s.material.nu, s.material.mu_l, s.material.mu_u, s.material.rate_star) == \
        (40e6, 0.2, 1.15, 1.5, 1.0)
    assert s.material.check_plane_strain() < 1.0
    assert s.weak.mu_l == 1.10 and s.total_time == 40.0          # the calibrated time scale
    assert s.disc_center == (0.0, 0.0)                             # the corner disc: one band
    assert s.top_displacement(40.0) == pytest.approx(-0.085 * 0.14)
    assert PlaneStrainSetup.from_scene("plane_strain_diamond").disc_center == (0.0, 0.07)
    assert PlaneStrainSetup.from_scene("plane_strain_140x40", mesh_size_mm=2).width == 0.04


def test_physical_time_scale_and_elastic_out_of_plane_stress(tmp_path):
    text = (SCENES / "plane_strain.toml").read_text()
    text = text.replace('time_scale = "pseudo"', 'time_scale = "physical"').replace(
        'sigma_zz = "sigma_r"', 'sigma_zz = "elastic"').replace(
        'file = "dilation_mooney.csv"', f'file = "{SCENES / "dilation_mooney.csv"}"')
    (tmp_path / "s.toml").write_text(text)
    s = PlaneStrainSetup.from_scene(tmp_path / "s.toml")
    assert s.axial_rate == pytest.approx(0.014 / 3600)            # 1.4 %/h in 1/s
    assert s.total_time == pytest.approx(0.085 / (0.014 / 3600))
    assert s.sigma_zz == pytest.approx(0.2 * (-210e3 - 105e3))


def test_regularized_rate_independent_is_a_linear_viscosity():
    mat = PlaneStrainSetup.from_scene("plane_strain", model="rate-independent").material
    reg = regularized(mat, 0.01)
    rate = np.array([0.0, 0.1, 1.0, 100.0])
    mu, dmu = reg.mu_bar_law(rate)
    # linear up to rate/R = 1e-4 at the highest rate here (R = 1e6)
    assert np.allclose(mu - 1.15, 0.01 * rate, rtol=2e-4) and np.allclose(dmu, 0.01, rtol=3e-4)
    assert regularized(mat, 0.0) is mat
    rd = mat.with_model("rate-dependent")
    assert regularized(rd, 0.01) is rd             # only the rate-independent model is touched


def test_the_4_percent_variant_is_the_default_path_cut_short():
    """plane_strain_to4pct (the band-width study at one strain) ends at εa = 4 % with the
    default's axial rate and nominal step; nothing else differs, so up to 4 % it is the same run."""
    from dataclasses import replace

    full, short = PlaneStrainSetup.from_scene("plane_strain"), PlaneStrainSetup.from_scene("plane_strain_to4pct")
    assert short.axial_strain_end == 0.04 and short.axial_strain_end < full.axial_strain_end
    assert short.axial_rate == pytest.approx(full.axial_rate, rel=1e-14)
    assert short.total_time / short.steps == pytest.approx(full.total_time / full.steps, rel=1e-14)
    same = replace(short, axial_strain_end=full.axial_strain_end, steps=full.steps, total_time=full.total_time,
                   frames=full.frames, scene_path=full.scene_path)
    assert same == full
