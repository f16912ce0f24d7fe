"""Short-wave ellipticity of the gradient law along the scene's homogeneous plane-strain path.

The tangent of `material.gradient.GradientLaw` at fixed ε̄ is the limit of waves much shorter
than ℓ, so the acoustic tensor of that tangent tells whether the gradient modulus g removes
the local law's loss of ellipticity at short waves.  For each g, the minimum over band normals
and over the path of det A (scaled by the elastic C11·C44) and the first strain where it is
<= 0.  The path is the material-point driver's (held lateral stress, εzz = 0) at the scene's
rate; ε̄ = εs there (a uniform state), so the stress is the local law's.

    PYTHONPATH=. python3 scripts/band_experiments/short_wave_ellipticity.py [SCENE] [g ...]
"""
import sys

import numpy as np

from fenics_granular.analysis.acoustic import localization
from fenics_granular.material.driver import mixed_control
from fenics_granular.material.gradient import GradientLaw
from fenics_granular.material.granular import return_map
from fenics_granular.scenes.plane_strain.setup import PlaneStrainSetup

STEPS = 400


def path(setup):
    """(states before each step, strains, dt) of the homogeneous path to the scene's εa."""
    mat = setup.material
    axial = -np.linspace(0.0, setup.axial_strain_end, STEPS + 1)[1:]
    dt = setup.total_time / STEPS
    state = mat.law.initial_state(1, 4, stress=setup.initial_stress)
    states, strains, strain = [], [], np.zeros(4)
    for eps in axial:
        before = state.copy()
        upd = mixed_control(mat.law, state, strain, [eps], dt, [0], [setup.sigma_r])[0][0]
        strain = upd.strain[0].copy()
        states.append(before)
        strains.append(upd.strain.copy())
    return states, strains, dt, -axial


def scan(setup, g, states, strains, dt, axial):
    """(min det A / (C11 C44) over the path, first εa where it is <= 0 or None)."""
    law = setup.material.law
    C = law.elastic_tangent(4)
    dets = []
    for st, eps in zip(states, strains):
        local = return_map(law, st, eps, dt, tangent=g == 0)
        upd = local if g == 0 else GradientLaw(law, 1e-3, g).evaluate(
            eps, st, dt, nonlocal_value=local.eps_s)
        dets.append(float(localization(upd.tangent[0], scale=C[0, 0] * C[3, 3] / 2)["det_min"]))
    dets = np.array(dets)
    below = np.flatnonzero(dets <= 0)
    return dets.min(), (axial[below[0]] if len(below) else None)


def main(argv):
    scene = argv[0] if argv else "plane_strain"
    gs = [float(g) for g in argv[1:]] or [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 8.0]
    setup = PlaneStrainSetup.from_scene(scene)
    states, strains, dt, axial = path(setup)
    for g in gs:
        worst, onset = scan(setup, g, states, strains, dt, axial)
        where = "never" if onset is None else f"at εa = {100 * onset:.2f} %"
        print(f"g = {g:4.1f}: min det A/(C11 C44) = {worst:+.3e}; det A <= 0 {where}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
