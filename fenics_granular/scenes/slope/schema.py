"""The slope scene's schema (see `scenes.schema`): [layer], [run] and [figures]."""
from ..schema import Cross, Key, Schema, between, ge, gt
from .solver import SCHEMES

_ANGLES = between(0, 90)

SCHEMA = Schema("slope", {
    "layer": {
        "rho": Key("number", 2500.0, gt(0), "kg/m^3"),
        "g": Key("number", 9.81, gt(0), "m/s^2"),
        "H": Key("number", 0.024, gt(0), "m"),
        "particle_radius": Key("number", 1.2e-3, gt(0), "m"),
        "n_z": Key("integer", 20, ge(1), "cells over the height"),
    },
    "run": {
        "scheme": Key("string", "implicit", choices=tuple(sorted(SCHEMES))),
        "dt": Key("number", 0.0, ge(0), "s, 0 = automatic"),
        "dt_safety": Key("number", 0.5, between(0, 1, (False, True))),
        "dt_max": Key("number", 2e-3, gt(0), "s"),
        "t_end": Key("number", 40.0, gt(0), "s"),
        "steady_tol": Key("number", 1e-9, gt(0)),
        "profile_times": Key("numbers", [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0], ge(0), "s"),
    },
    "figures": {
        "angles": Key("numbers", [22.0, 23.0, 23.5, 24.0], _ANGLES, "degrees"),
        "fig12_angle": Key("number", 22.0, _ANGLES, "degrees"),
        "fig12_t_end": Key("number", 12.0, gt(0), "s"),
    },
}, cross=(
    Cross("layer", "particle_radius",
          lambda t: 2 * t["layer"]["particle_radius"] <= t["layer"]["H"],
          lambda t: "a number > 0 with a diameter at most the layer height H = "
                    f"{t['layer']['H']:g} m"),
))
