"""The consistent tangent against central finite differences of the return map, per regime."""
import numpy as np
import pytest

from fenics_granular.material import (APEX, CONE, ELASTIC, Material, PeakDilatancy,
                                      TableDilatancy, return_map)

H = 1e-8


def random_states(mat, n, ncomp, rng):
    """Points around a confined state with random history, strain increments of both signs."""
    s0 = np.zeros(ncomp)
    s0[:3] = -1e5
    st = mat.law.initial_state(n, ncomp, stress=s0 + rng.normal(0, 2e4, (n, ncomp)))
    st.eps_s[:] = rng.uniform(0.0, 0.15, n)
    st.rate[:] = np.where(rng.random(n) < 0.5, rng.uniform(0, 0.5, n), 0.0)
    # scaled so some points stay elastic, most reach the cone and some pass the apex
    scale = rng.choice([2e-4, 2e-3, 2e-2], size=(n, 1))
    tension = np.where(rng.random((n, 1)) < 0.15, 0.02, 0.0) * (np.arange(ncomp) < 3)
    return st, rng.normal(0, 1, (n, ncomp)) * scale + tension


def fd_error(mat, st, strain, dt):
    upd = return_map(mat.law, st, strain, dt)
    n, nc = strain.shape
    err = np.zeros(n)
    same = np.ones(n, bool)
    for j in range(nc):
        hi, lo = strain.copy(), strain.copy()
        hi[:, j] += H
        lo[:, j] -= H
        up, dn = (return_map(mat.law, st, e, dt, tangent=False) for e in (hi, lo))
        same &= (up.regime == upd.regime) & (dn.regime == upd.regime)
        fd = (up.stress - dn.stress) / (2 * H)
        err = np.maximum(err, np.abs(fd - upd.tangent[:, :, j]).max(axis=1) / mat.E)
    return upd, err, same


TABLE = TableDilatancy.from_psi([0.0, 0.02, 0.05, 0.1, 0.3], [0.0, 12.0, 16.0, 6.0, 0.0])
MATERIALS = {
    "rate-dependent": Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                               dilatancy=PeakDilatancy(0.27, 0.02)),
    "rate-independent": Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                                 dilatancy=PeakDilatancy(0.27, 0.02), model="rate-independent"),
    "no-dilatancy": Material(E=20e6, nu=0.3, mu_l=0.9, mu_u=1.6, rate_star=0.0085,
                             model="no-dilatancy"),
    "table": Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0, dilatancy=TABLE),
}


@pytest.mark.parametrize("name", MATERIALS)
@pytest.mark.parametrize("ncomp", [4, 6])
def test_tangent_matches_central_differences(name, ncomp):
    """Elastic and cone points, and among the cone points those near the apex (returned |p| below
    a fifth of the 100 kPa confinement: a -> 1, the hardest part of the cone tangent).  Apex points
    are not checked here: their stress is exactly zero on the whole stencil, so central
    differences would compare zero with zero (the apex return is tested in test_return_map)."""
    mat = MATERIALS[name]
    rng = np.random.default_rng(7 + ncomp)
    st, strain = random_states(mat, 3000, ncomp, rng)
    upd, err, same = fd_error(mat, st, strain, dt=0.05)
    if name == "table":  # the piecewise-linear table has kinks at its rows
        e = np.asarray(TABLE.eps_s)
        same &= np.abs(upd.eps_s[:, None] - e[None]).min(axis=1) > 1e-5
    p = upd.stress[:, :3].mean(axis=1)
    groups = {"elastic": upd.regime == ELASTIC, "cone": upd.regime == CONE,
              "cone near the apex": (upd.regime == CONE) & (np.abs(p) < 2e4)}
    for group, where in groups.items():
        pts = same & where
        assert pts.sum() > 30, f"too few {group} points to test"
        assert err[pts].max() < 1e-6, (group, err[pts].max())
    assert (same & (upd.regime == APEX)).sum() > 30      # the states do reach the apex


def test_cone_tangent_is_not_symmetric_and_rate_term_matters():
    mat = MATERIALS["rate-dependent"]
    rng = np.random.default_rng(1)
    st, strain = random_states(mat, 500, 6, rng)
    upd = return_map(mat.law, st, strain, 0.05)
    T = upd.tangent[upd.regime == CONE]
    asym = np.abs(T - T.transpose(0, 2, 1)).max(axis=(1, 2)) / mat.E
    assert asym.min() > 1e-3  # non-associative: β ≠ μ
    slow = return_map(mat.law, st, strain, 1e6)  # rate term vanishes as Δt → ∞
    cone = (upd.regime == CONE) & (slow.regime == CONE)
    assert np.abs(slow.tangent[cone] - upd.tangent[cone]).max() > 1e-3 * mat.E
