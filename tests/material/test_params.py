"""Parameter validation names the parameter, its value and the allowed range; laws' closed forms."""
import math

import numpy as np
import pytest

from fenics_granular.material import (Material, ParameterError, PeakDilatancy,
                                      PlaneStrainBoundWarning, ResidualFriction, TableDilatancy,
                                      psi_to_beta)
from fenics_granular.material.evolution import plane_strain_sin_phi

GOOD = dict(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0)


@pytest.mark.parametrize("key,value,allowed", [
    ("E", 0.0, "> 0"), ("E", -1.0, "> 0"),
    ("nu", 0.5, r"\(-1, 0.5\)"), ("nu", -1.0, r"\(-1, 0.5\)"),
    ("mu_u", 1.0, ">= mu_l"), ("rate_star", 0.0, "> 0"), ("E", float("nan"), "finite"),
    ("model", "bingham", "one of"),
])
def test_bad_material_parameters_are_named(key, value, allowed):
    with pytest.raises(ParameterError, match=rf"{key} = .*{allowed}"):
        Material(**{**GOOD, key: value})


@pytest.mark.parametrize("kw,name", [({"beta_star": -0.1, "eps_star": 0.02}, "beta_star"),
                                     ({"beta_star": 0.2, "eps_star": 0.0}, "eps_star")])
def test_bad_dilatancy_parameters_are_named(kw, name):
    with pytest.raises(ParameterError, match=name):
        PeakDilatancy(**kw)


def test_bad_tables_are_refused(tmp_path):
    with pytest.raises(ParameterError, match="strictly increasing"):
        TableDilatancy.from_psi([0.0, 0.05, 0.03], [0, 10, 5])
    # the column at fault is named (a NaN beta was reported as the eps_s column)
    message = r"^dilatancy table beta = \[0.0, nan\] is not allowed; expected finite"
    with pytest.raises(ParameterError, match=message):
        TableDilatancy(eps_s=(0.0, 0.02), beta=(0.0, float("nan")))
    bad = tmp_path / "bad.csv"
    bad.write_text("eps_s,psi_deg\n0.0,0\n0.1,ten\n")
    with pytest.raises(ParameterError, match="malformed row"):
        TableDilatancy.from_csv(bad)
    bad.write_text("strain,angle\n0,0\n1,1\n")
    with pytest.raises(ParameterError, match="header"):
        TableDilatancy.from_csv(bad)


def test_eq29_peaks_at_eps_star_and_integrates_to_e_beta_eps():
    law = PeakDilatancy(0.2, 0.05)
    e = np.linspace(0, 2.0, 200001)
    b, db = law(e)
    assert abs(e[np.argmax(b)] - 0.05) < 1e-4 and abs(b.max() - 0.2) < 1e-12
    trapezoid = getattr(np, "trapezoid", getattr(np, "trapz", None))
    np.testing.assert_allclose(trapezoid(b, e), 0.2 * 0.05 * math.e, rtol=1e-6)
    np.testing.assert_allclose(db[1:-1], np.gradient(b, e)[1:-1], atol=1e-4)


def test_eq210_limits_half_point_and_inverse():
    law = ResidualFriction(0.9, 1.6, 0.0085)
    m, dm = law(np.array([0.0, 0.0085, 1e9]))
    np.testing.assert_allclose(m, [0.9, 1.25, 1.6], atol=1e-9)
    assert np.isfinite(dm).all()
    np.testing.assert_allclose(law.inverse(law(0.04)[0]), 0.04)


def test_psi_mappings():
    np.testing.assert_allclose(psi_to_beta(np.radians(15.0)), math.tan(math.radians(15)))
    beta = psi_to_beta(np.radians(15.0), "plane-strain")
    s = math.sqrt(3) * beta / math.sqrt(9 - beta**2)      # sin ψ_ps (docs/model.md)
    np.testing.assert_allclose(s, math.sin(math.radians(15)))


def test_plane_strain_bound():
    phi_ps = math.degrees(math.asin(plane_strain_sin_phi(1.15, 0.0)))
    np.testing.assert_allclose(phi_ps, 41.6, atol=0.05)
    mat = Material(**GOOD, dilatancy=PeakDilatancy(math.tan(math.radians(15)), 0.02))
    with pytest.warns(PlaneStrainBoundWarning, match="mu_u = 1.5"):
        mat.check_plane_strain()
    with pytest.raises(ParameterError, match="sin\\(phi_ps\\)"):
        mat.check_plane_strain(refuse=True)
    assert mat.with_model("rate-independent").check_plane_strain() < 1
