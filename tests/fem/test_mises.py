"""A second law plugged into `PlasticityProblem` (von Mises, linear hardening), checked against
closed forms on one and two ranks (`mises_cases.py`), and its consistent tangent by finite
differences."""

import numpy as np
import pytest

from fenics_granular.material.mises import MisesLaw

from mises_cases import E, H, NU
from mpi_run import mpirun_json


def test_tangent_is_the_derivative_of_the_stress():
    law = MisesLaw(E=200e9, nu=0.3, sigma_y=250e6, H=2e9)
    rng = np.random.default_rng(1)
    n = 400
    st = law.initial_state(n, 4, stress=rng.normal(0, 80e6, (n, 4)))
    st.eps_p[:] = rng.uniform(0, 0.01, n)
    eps = rng.normal(0, 2e-3, (n, 4))
    r = law.evaluate(eps, st, 1.0)
    assert 0.3 < r.extra["plastic"].mean() < 1.0            # both regimes present
    for j in range(4):
        hi, lo = eps.copy(), eps.copy()
        hi[:, j] += 1e-8
        lo[:, j] -= 1e-8
        fd = (law.evaluate(hi, st, 1.0).stress - law.evaluate(lo, st, 1.0).stress) / 2e-8
        assert np.abs(fd - r.tangent[:, :, j]).max() <= 1e-7 * law.E
    # on the yield surface after the step: q = σy + H εp at the plastic points
    q = r.extra["q"][r.extra["plastic"] > 0]
    assert np.allclose(q, law.sigma_y + law.H * r.eps_p[r.extra["plastic"] > 0], rtol=1e-12)


def _cases(n, out):
    return mpirun_json(n, "mises_cases.py", out, timeout=300)


@pytest.mark.mpi
@pytest.mark.dolfinx
def test_closed_forms_on_one_and_two_ranks(tmp_path):
    runs = [_cases(n, tmp_path / f"{n}.json") for n in (1, 2)]
    for run in runs:
        tau, closed = np.array(run["shear"]["tau"]), np.array(run["shear"]["closed"])
        assert np.abs(tau - closed).max() <= 1e-8 * np.abs(closed).max()     # homogeneous: exact
        # independent of the closed form's own expression: elastic τ = Gγ at the first step,
        # and the plastic slope dτ/dγ = GH/(3G + H) of linear hardening in shear
        G, d_gamma = E / (2 * (1 + NU)), 0.05 / 12
        assert tau[0] == pytest.approx(G * d_gamma, rel=1e-8)
        assert (tau[-1] - tau[-2]) / d_gamma == pytest.approx(G * H / (3 * G + H), rel=1e-6)
        assert run["shear"]["plastic"] == 1.0
        cav = run["cavity"]
        assert abs(cav["error"]) <= 0.01 and cav["failed_steps"] == 0, cav
        assert cav["mean_iterations"] <= 6 and cav["last_change"] <= 1e-3, cav
    one, two = runs
    assert np.allclose(one["shear"]["tau"], two["shear"]["tau"], rtol=1e-10)
    assert two["cavity"]["plateau"] == pytest.approx(one["cavity"]["plateau"], rel=1e-8)
