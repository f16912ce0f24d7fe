"""The material-point driver runs any `Law` through `evaluate`: a law of the test's own and von
Mises against closed forms, and the granular law's paths unchanged to the last digit."""
import numpy as np
import pytest

from fenics_granular.material import IsotropicElastic, Law, MisesLaw, Response, driver

from driver_cases import FIXTURE, arrays, paths  # tests/material is on sys.path

E, NU = 30e6, 0.3


class LinearElastic(IsotropicElastic, Law):
    """The smallest law a user could write: linear elasticity, no history."""

    def __init__(self, E, nu):
        self.E, self.nu = E, nu

    def evaluate(self, strain, state, dt, guess=None):
        C = self.elastic_tangent(strain.shape[1])
        stress = state.stress + (strain - state.strain) @ C.T
        return Response(stress, strain.copy(), np.broadcast_to(C, (len(strain),) + C.shape), {})


def test_a_law_of_ones_own_through_the_triaxial_path():
    """Lateral stresses held: the axial stress grows by E Δεa, the lateral strain by −ν Δεa."""
    h = driver.triaxial(LinearElastic(E, NU), confining=50e3, axial_rate=1e-3,
                        axial_strain=1e-3, n_steps=10)
    eps_a = -h["axial_strain"]
    np.testing.assert_allclose(h["stress"][:, 1], -50e3 + E * eps_a, rtol=1e-12)
    np.testing.assert_allclose(h["stress"][:, [0, 2]], -50e3, rtol=1e-12)
    np.testing.assert_allclose(h["strain"][:, [0, 2]], -NU * eps_a[:, None] * [1, 1], rtol=1e-9)
    assert "local_iterations" not in h and "eps_s" not in h


@pytest.mark.parametrize("H", [0.0, 0.05 * E], ids=["perfect", "hardening"])
def test_mises_under_uniaxial_stress_matches_the_closed_form(H):
    """Uniaxial stress (every component but the axial one stress-free): slope E up to the yield
    stress σy, then EH/(E + H) (σ = σy + H εp, ε = σ/E + εp), the plastic flow isochoric."""
    law, sigma_y = MisesLaw(E, NU, sigma_y=100e3, H=H), 100e3
    strains = -np.linspace(0.0, 4 * sigma_y / E, 41)[1:]
    state = law.initial_state(1, 6)
    free = [0, 2, 3, 4, 5]
    responses, _ = driver.mixed_control(law, state, np.zeros(6), strains, 1.0, free, [0.0] * 5)
    eps = -strains
    sigma = -np.array([r.stress[0, 1] for r in responses])
    eps_p = np.maximum(eps - sigma_y / E, 0.0) * E / (E + H)
    np.testing.assert_allclose(sigma, np.minimum(E * eps, sigma_y + H * eps_p), rtol=1e-9)
    np.testing.assert_allclose([r.eps_p[0] for r in responses], eps_p, atol=1e-12)
    lateral = np.array([r.strain[0, 0] for r in responses])
    np.testing.assert_allclose(lateral, NU * sigma / E + 0.5 * eps_p, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose([r.stress[0, free] for r in responses], 0.0, atol=1e-3)


@pytest.fixture(scope="module")
def recorded():
    with np.load(FIXTURE) as data:
        return {key: data[key] for key in data.files}


def test_granular_paths_are_those_of_the_return_map_driver(recorded):
    """Every column of the triaxial and plane-strain paths (three models, a table), their
    order, dtypes and local residuals: those recorded before the driver ran laws through
    `evaluate` — bit for bit on the machine that recorded them; on another CPU (2026-12-25, an
    AMD EPYC with AVX-512) round-off differs from the first ulp and grows along the
    rate-independent paths to 4.2e-14 of a column's largest value (1.5e-13 for the local
    Newton's residuals, which end at round-off).  Asserted at 1e-12: far below any change of
    the computation; integer columns (iterations, regimes) exactly."""
    for name, history in paths():
        for key, value in arrays(name, history).items():
            assert value.dtype == recorded[key].dtype, key
            ref = recorded[key]
            if ref.dtype.kind != "f":
                np.testing.assert_array_equal(value, ref, err_msg=key)
                continue
            tol = 1e-12 * np.abs(ref).max(initial=0.0)
            np.testing.assert_allclose(value, ref, rtol=0.0, atol=tol, err_msg=key)
