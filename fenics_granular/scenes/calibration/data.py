"""The calibration data file (TOML, see `cli`) and the --fix values: read and validated."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...errors import ParameterError, require
from ...tables import read_csv
from ..config import read_text, read_toml
from .fit import dilatancy_samples
from .schema import PARAMS, SCHEMA


def parse_fix(items):
    """{name: value} of NAME=VALUE strings, NAME in PARAMS."""
    fix = {}
    for item in items:
        name, sep, value = item.partition("=")
        require("--fix", item, sep == "=" and name.strip() in PARAMS,
                f"NAME=VALUE with NAME in {list(PARAMS)}")
        try:
            fix[name.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--fix {item!r}: value {value!r} is not a number") from None
        require("--fix", item, math.isfinite(fix[name.strip()]), "NAME=VALUE with a finite VALUE")
    return fix


def load_data(path):
    """Read a calibration TOML (checked against `schema.SCHEMA`) -> dict(residual=(rates,
    mu_bar), curves=[(label, eps_s, eps_v)], fix={}, reference={}, description)."""
    path = Path(path)
    data = SCHEMA.resolve(read_toml(path, "data file"), path)
    points = data["residual"]
    curves = [_curve(c, i, path) for i, c in enumerate(data["curve"])]
    if not (points or curves):
        raise ParameterError(f"{path}: no [[residual]] points and no [[curve]] tables; expected "
                             "[[residual]] points and/or [[curve]] tables")
    return {"residual": (np.array([p["rate"] for p in points], float),
                         np.array([p["mu_bar"] for p in points], float)),
            "curves": curves, "fix": {k: float(v) for k, v in data["fix"].items()},
            "reference": dict(data["reference"]), "description": data["description"]}


def _curve(c, i, path):
    label = c.get("label", f"curve {i + 1}")
    if "file" in c:
        csv = path.parent / c["file"]
        read_text(csv, f"{path}: [[curve]] {label} file")          # unreadable / not UTF-8: named
        try:
            table = read_csv(csv)
        except (ValueError, IndexError):
            raise ParameterError(f"{path}: [[curve]] {label} file {c['file']!r} is not a CSV "
                                 "table; expected a header row eps_s, eps_v and rows of "
                                 "numbers") from None
        require(f"{c['file']} columns", list(table), {"eps_s", "eps_v"} <= set(table),
                "eps_s and eps_v")
        eps_s, eps_v = table["eps_s"], table["eps_v"]
    else:
        require(f"{path}: [[curve]] {label}", sorted(c), {"eps_s", "eps_v"} <= set(c),
                "eps_s and eps_v arrays (or file)")
        eps_s, eps_v = np.asarray(c["eps_s"], float), np.asarray(c["eps_v"], float)
    sign = c["eps_v_sign"]
    dilatancy_samples(eps_s, eps_v)  # validates the grid
    return label, np.asarray(eps_s, float), sign * np.asarray(eps_v, float)
