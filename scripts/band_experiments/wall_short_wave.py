"""The gradient modulus that keeps the short waves of the limit-load cone elliptic.

A point of Rankine's active state (`studies.limit_loads.active_wall`): the vertical stress held
at σv, the horizontal strain extended, εzz = 0, from the geostatic K0 start to 30 σv/(2G) in N
equal steps.  At the last step g_crit is the g at which det A of the gradient law's tangent at
fixed ε̄ (the short-wave limit) reaches 0 (bisection); the deficit is a hardening g|p| against
the shear modulus, so g_crit |p|/G is printed too.  More steps give the continuum tangent,
whose g_crit is Rudnicki–Rice's: g|p|/3 = h_crit (`analysis.acoustic.hardening_modulus`), also
printed.

    PYTHONPATH=. python3 scripts/band_experiments/wall_short_wave.py [E/|p| [σv kPa [N ...]]]
"""
import sys

import numpy as np

from fenics_granular.analysis.acoustic import (intermediate_deviator_ratio, localization,
                                               rudnicki_rice)
from fenics_granular.material.driver import mixed_control
from fenics_granular.material.evolution import plane_strain_sin_phi
from fenics_granular.material.gradient import GradientLaw
from fenics_granular.material.granular import return_map
from fenics_granular.studies.limit_loads import cone

SV_MEAN = 38e3         # the wall's mean vertical stress q + γH/2 [Pa]: E = E/|p| × this


def last_step(law, sv, n, mu=1.0, beta=0.5):
    """(state before, strain of) the n-th of n steps of the active path at σv = `sv` [Pa]."""
    k0 = 1.0 - float(plane_strain_sin_phi(mu, beta))
    # index 1 is the driven one: here the horizontal direction; index 0 (vertical) is held
    state = law.initial_state(1, 4, stress=np.array([[sv, k0 * sv, 0.5 * (1 + k0) * sv, 0.0]]))
    strain = np.zeros(4)
    for e in np.linspace(0.0, 30.0 * abs(sv) / (2.0 * law.G), n + 1)[1:]:
        before = state.copy()
        strain = mixed_control(law, state, strain, [e], 1.0, [0], [sv])[0][0].strain[0].copy()
    return before, strain[None, :]


def critical_g(E_over_p, sv, n):
    law = cone(E_over_p * SV_MEAN, 1.0, 0.5).law
    state, strain = last_step(law, sv, n)
    local = return_map(law, state, strain, 1.0)
    scale = (law.K + 4.0 * law.G / 3.0) * law.G

    def det(g):
        upd = GradientLaw(law, 1.0, g).evaluate(strain, state, 1.0, nonlocal_value=local.eps_s)
        return float(localization(upd.tangent[0], scale=scale)["det_min"])

    lo, hi = 1e-6, 1e6
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if det(mid) < 0 else (lo, mid)
    p = float(local.stress[0, :3].sum()) / 3.0
    d0 = float(localization(local.tangent[0], scale=scale)["det_min"])
    rr = rudnicki_rice(1.0, 0.5, intermediate_deviator_ratio(local.stress[0]), law.nu)
    return hi, d0, p, law.G, 3.0 * float(rr["h_crit_over_G"]) * law.G / abs(p)


def main(argv):
    E_over_p = float(argv[0]) if argv else 1e4
    sv = -1e3 * float(argv[1]) if len(argv) > 1 else -20e3         # the wall's surface
    for n in [int(a) for a in argv[2:]] or [30, 120, 600, 3000]:
        g, d0, p, G, closed = critical_g(E_over_p, sv, n)
        print(f"E/|p| {E_over_p:g}, σv {sv / 1e3:g} kPa, {n} steps: g_crit {g:.1f} "
              f"(g_crit |p|/G {g * abs(p) / G:.4f}; local det A {d0:+.2e}, p {p / 1e3:.2f} kPa); "
              f"Rudnicki-Rice {closed:.1f}")


if __name__ == "__main__":
    main(sys.argv[1:])
