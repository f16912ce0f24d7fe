"""The stability matrix (issue 5) in the suite: every material-point case converges and passes
its check; two finite-element cases (the reference scene, and the unconfined sample whose
documented answer is a named stepping error); and expected failures are matched by their
message, so that a timeout, a traceback or another error never passes as one."""
import numpy as np
import pytest

from fenics_granular.studies.cases import Outcome, run_case
from fenics_granular.studies.stability_points import material_point_cases

CASES = {name: (kind, fn, exp) for name, kind, fn, exp in material_point_cases()}


@pytest.mark.parametrize("name", list(CASES))
def test_material_point_case_converges_and_passes_its_check(name):
    kind, fn, exp = CASES[name]
    row = run_case(name, kind, fn, exp)
    assert row["converged"] and row["check_passed"] and not row["nan_seen"], row


def test_matrix_cases_are_distinct():
    names = [name for name, *_ in material_point_cases()]
    assert len(names) == len(set(names)) == 24


class Failed(RuntimeError):
    pass


EXPECTED = (Failed, r"^exit 3: fenics_granular plane-strain: error: load step at t = 0 did not converge",
            "the named stepping error")


def _raises(message, kind=Failed):
    def case():
        raise kind(message)
    return case


@pytest.mark.parametrize("fn, passed", [
    (_raises("exit 3: fenics_granular plane-strain: error: load step at t = 0 did not converge with dt = 1"), True),
    (_raises("timeout after 1800 s"), False),
    (_raises("exit 1: traceback: ZeroDivisionError: float division by zero"), False),
    (_raises("exit 3: fenics_granular plane-strain: error: 12 steps under lateral control"), False),
    (_raises("exit 3: fenics_granular plane-strain: error: load step at t = 0 did not converge", ValueError), False),
    (lambda: Outcome([1], "a solution", True), False),
], ids=["the named error", "timeout", "traceback", "another named error", "another type", "a solution"])
def test_an_expected_failure_is_matched_by_its_message(fn, passed):
    row = run_case("case", "test", fn, EXPECTED)
    assert row["check_passed"] is passed, row


@pytest.mark.dolfinx
@pytest.mark.parametrize("tag", ["reference", "unconfined"])
def test_finite_element_case(tag):
    from fenics_granular.studies.stability_fem import fem_cases

    name, kind, fn, exp = next(c for c in fem_cases() if tag in c[0])
    if tag == "reference":
        # the case's own check admits σ1/σ3 in [1, 246]; the peak on this 16 mm mesh measured
        # 6.837 (the finer meshes' 6.5–7.3), pinned to 2 %
        out = fn()
        finite = all(np.isfinite(np.asarray(a, float)).all() for a in out.arrays)
        assert out.passed and finite, out.check
        assert max(out.arrays[1]) == pytest.approx(6.837, rel=0.02), out.check
        return
    row = run_case(name, kind, fn, exp)
    assert row["check_passed"] and not row["nan_seen"], row
    assert row["converged"] is (exp is None), row
