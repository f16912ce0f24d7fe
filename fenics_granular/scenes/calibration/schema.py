"""The calibration data file's schema (see `scenes.schema` and `cli`): [[residual]] points,
[[curve]] tables, [fix], [reference] and a description."""
from ..schema import OPTIONAL, REQUIRED, Key, Schema, gt
from .fit import DILATANCY_PARAMS, RESIDUAL_PARAMS

PARAMS = RESIDUAL_PARAMS + DILATANCY_PARAMS
_PARAM = Key("number", OPTIONAL)

SCHEMA = Schema("calibration data", {
    "fix": {k: _PARAM for k in PARAMS},
    "reference": {"source": Key("string", OPTIONAL), **{k: _PARAM for k in PARAMS}},
}, required=(), free_tables=(), arrays={
    "residual": {"rate": Key("number", REQUIRED, gt(0), "1/s"),
                 "mu_bar": Key("number", REQUIRED, gt(0))},
    "curve": {"label": Key("string", OPTIONAL), "eps_s": Key("numbers", OPTIONAL),
              "eps_v": Key("numbers", OPTIONAL),
              "file": Key("string", OPTIONAL,
                          unit="CSV with columns eps_s, eps_v, relative to the data file"),
              "eps_v_sign": Key("integer", 1, choices=(1, -1))},
}, top={"description": Key("string", "")})
