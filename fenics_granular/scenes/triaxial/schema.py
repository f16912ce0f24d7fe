"""The triaxial scene's schema (see `scenes.schema`): [loading] and [figures]."""
from ..schema import Key, Schema, between, ge, gt

SCHEMA = Schema("triaxial", {
    "loading": {
        "confining": Key("number", 25e3, gt(0), "Pa, lateral compression held"),
        "axial_rate": Key("number", 0.002, gt(0), "1/s"),
        "axial_strain": Key("number", 0.5, between(0, 1, (False, True))),
        "steps": Key("integer", 1000, ge(1)),
    },
    "figures": {
        "rates": Key("numbers", [], gt(0), "1/s"),
    },
})
# command-line overrides: flag -> (table, key)
FLAGS = {"--rate": ("loading", "axial_rate"), "--steps": ("loading", "steps")}
