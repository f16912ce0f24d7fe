"""ψ → β of a dilation-angle table and of the tan-psi law, against closed forms and the flow
rule: degrees read as degrees, the plane-strain mapping kept from file to law, β held past
the last row."""
import math

import numpy as np
import pytest

from fenics_granular.material import Material, TableDilatancy, psi_to_beta

GOOD = dict(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0)
PSI_DEG = [0.0, 6.0, 9.5, 4.0]
EPS_S = [0.0, 0.01, 0.02, 0.1]


def plane_strain_sin_psi(beta):
    """sin ψ of the plastic flow Δεp ∝ β/3 1 + √(3/2) n̂ with Δεzz = 0, from the principal
    components: n̂ is a unit deviator whose zz entry makes the out-of-plane flow vanish."""
    n2 = -beta / (3.0 * math.sqrt(1.5))
    # n1 + n3 = −n2, n1² + n3² = 1 − n2²: the in-plane pair
    half_diff = math.sqrt((2.0 * (1.0 - n2 * n2) - n2 * n2) / 4.0)
    n1, n3 = -n2 / 2 + half_diff, -n2 / 2 - half_diff
    e1, e3 = (beta / 3 + math.sqrt(1.5) * n for n in (n1, n3))
    return (e1 + e3) / (e1 - e3)          # dilation positive: sin ψ = Δεv/(Δε1 − Δε3)


@pytest.mark.parametrize("psi_deg", [3.0, 9.5, 25.0])
def test_plane_strain_mapping_matches_the_flow_rule(psi_deg):
    beta = float(psi_to_beta(math.radians(psi_deg), "plane-strain"))
    assert plane_strain_sin_psi(beta) == pytest.approx(math.sin(math.radians(psi_deg)), rel=1e-12)


def test_table_reads_degrees_and_holds_past_the_last_row():
    law = TableDilatancy.from_psi(EPS_S, PSI_DEG)
    np.testing.assert_allclose(law.beta, np.tan(np.radians(PSI_DEG)), rtol=1e-14)
    beta, slope = law(np.array([0.015, 0.1, 0.2, 5.0]))
    mid = 0.5 * (math.tan(math.radians(6.0)) + math.tan(math.radians(9.5)))   # linear in β
    np.testing.assert_allclose(beta, [mid] + [math.tan(math.radians(4.0))] * 3, rtol=1e-14)
    assert slope[0] == pytest.approx((law.beta[2] - law.beta[1]) / 0.01, rel=1e-12)
    assert np.array_equal(slope[1:], [0.0, 0.0, 0.0])


def _csv(tmp_path):
    path = tmp_path / "psi.csv"
    rows = "".join(f"{e},{p}\n" for e, p in zip(EPS_S, PSI_DEG))
    path.write_text("# test table\neps_s,psi_deg\n" + rows)
    return path


def _plane_strain_beta(psi_deg):
    s = np.sin(np.radians(psi_deg))
    return 3.0 * s / np.sqrt(3.0 + s * s)


def test_csv_table_keeps_its_mapping(tmp_path):
    law = TableDilatancy.from_csv(_csv(tmp_path), "plane-strain")
    np.testing.assert_allclose(law.beta, _plane_strain_beta(PSI_DEG), rtol=1e-14)


def test_scene_table_keeps_its_mapping(tmp_path):
    """The [material.dilatancy] table of a scene file, as `Material.from_dict` reads it."""
    dil = {"law": "table", "file": _csv(tmp_path).name, "psi_mapping": "plane-strain"}
    mat = Material.from_dict(dict(GOOD, dilatancy=dil), base_dir=tmp_path)
    np.testing.assert_allclose(mat.dilatancy.beta, _plane_strain_beta(PSI_DEG), rtol=1e-14)
    plain = Material.from_dict(dict(GOOD, dilatancy={"law": "table", "file": str(_csv(tmp_path))}))
    np.testing.assert_allclose(plain.dilatancy.beta, np.tan(np.radians(PSI_DEG)), rtol=1e-14)


def test_tan_psi_law_is_eq29_with_beta_star_tan_psi_star():
    dil = {"law": "tan-psi", "psi_star_deg": 9.5, "eps_star": 0.02}
    mat = Material.from_dict(dict(GOOD, dilatancy=dil))
    beta, _ = mat.dilatancy(np.array([0.02, 0.04]))
    b_star = math.tan(math.radians(9.5))
    np.testing.assert_allclose(beta, [b_star, b_star * 2.0 * math.exp(-1.0)], rtol=1e-14)
