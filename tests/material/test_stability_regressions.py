"""Cases of the stability matrix that once failed, kept as regressions (issue 5)."""
import pytest

from fenics_granular.studies.cases import run_case
from fenics_granular.studies.stability_points import material_point_cases

CASES = {name: (kind, fn, exp) for name, kind, fn, exp in material_point_cases()}
FIXED = [
    "stiff E = 40 GPa",                            # local tolerance was relative to q_tr ≫ q
    "rate-independent, E = 40 GPa, rate 1e3 /s",   # predictor overshoot onto the apex
    "no-dilatancy, E = 40 GPa, rate 1e3 /s",
    "zero confinement (cohesionless)",
    "one step of 5 % axial strain",
    "tensile unloading to the apex",
]


@pytest.mark.parametrize("name", FIXED)
def test_case_converges_and_passes_its_check(name):
    kind, fn, exp = CASES[name]
    row = run_case(name, kind, fn, exp)
    assert row["converged"] and row["check_passed"] and not row["nan_seen"], row


def test_matrix_has_at_least_20_distinct_cases():
    assert len(CASES) >= 20
