"""The calibration data file (TOML, see `cli`) and the --fix values: read and validated."""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from ...errors import ParameterError, require
from ...tables import read_csv
from .fit import DILATANCY_PARAMS, RESIDUAL_PARAMS, dilatancy_samples

PARAMS = RESIDUAL_PARAMS + DILATANCY_PARAMS
TOP_KEYS = {"description", "residual", "curve", "fix", "reference"}


def parse_fix(items):
    """{name: value} of NAME=VALUE strings, NAME in PARAMS."""
    fix = {}
    for item in items:
        name, sep, value = item.partition("=")
        require("--fix", item, sep == "=" and name.strip() in PARAMS, f"NAME=VALUE with NAME in {list(PARAMS)}")
        try:
            fix[name.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--fix {item!r}: value {value!r} is not a number") from None
    return fix


def load_data(path):
    """Read a calibration TOML -> dict(residual=(rates, mu_bar), curves=[(label, eps_s, eps_v)],
    fix={}, reference={})."""
    path = Path(path)
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except OSError as exc:
        raise ParameterError(f"data = {str(path)!r} cannot be read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"data file {path}: {exc}") from None
    unknown = set(data) - TOP_KEYS
    require(f"{path.name} tables", sorted(unknown), not unknown, f"a subset of {sorted(TOP_KEYS)}")
    points = data.get("residual", [])
    for i, pt in enumerate(points):
        require(f"{path.name} [[residual]] #{i + 1}", sorted(pt), {"rate", "mu_bar"} <= set(pt),
                "keys rate [1/s] and mu_bar")
    curves = [_curve(c, i, path) for i, c in enumerate(data.get("curve", []))]
    require(f"{path.name}", "no data", bool(points or curves), "[[residual]] points and/or [[curve]] tables")
    fix = {k: float(v) for k, v in data.get("fix", {}).items()}
    parse_fix([f"{k}={v}" for k, v in fix.items()])  # names checked
    return {"residual": (np.array([p["rate"] for p in points], float), np.array([p["mu_bar"] for p in points], float)),
            "curves": curves, "fix": fix, "reference": dict(data.get("reference", {})),
            "description": data.get("description", "")}


def _curve(c, i, path):
    label = str(c.get("label", f"curve {i + 1}"))
    if "file" in c:
        table = read_csv(path.parent / c["file"])
        require(f"{c['file']} columns", list(table), {"eps_s", "eps_v"} <= set(table), "eps_s and eps_v")
        eps_s, eps_v = table["eps_s"], table["eps_v"]
    else:
        require(f"[[curve]] {label}", sorted(c), {"eps_s", "eps_v"} <= set(c), "eps_s and eps_v arrays (or file)")
        eps_s, eps_v = np.asarray(c["eps_s"], float), np.asarray(c["eps_v"], float)
    sign = c.get("eps_v_sign", 1)
    require(f"[[curve]] {label} eps_v_sign", sign, sign in (1, -1), "1 (dilation positive) or -1")
    dilatancy_samples(eps_s, eps_v)  # validates the grid
    return label, np.asarray(eps_s, float), sign * np.asarray(eps_v, float)
