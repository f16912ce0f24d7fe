"""Scene files: TOML with a [material] table (see `Material.from_dict`) and the scene's tables,
read and checked against the scene kind's `schema.Schema` before anything runs.

A scene name without a path (``triaxial``) means the default file shipped in this package: each
scene's sub-package holds its own (``plane_strain/plane_strain_140x40.toml``,
``slope/slope.toml``, ...).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import ParameterError, did_you_mean
from ..material.params import MODELS, Material
from .schema import REQUIRED, Key, Schema

HERE = Path(__file__).parent

# [material]: types and required keys here; ranges are `Material`'s own (its errors pass through)
MATERIAL = Schema("material", {"material": {
    "model": Key("string", "rate-dependent", choices=MODELS),
    "E": Key("number", REQUIRED, unit="Pa"), "nu": Key("number", REQUIRED),
    "mu_l": Key("number", REQUIRED), "mu_u": Key("number", REQUIRED),
    "rate_star": Key("number", REQUIRED, unit="1/time"),
    "dilatancy": Key("table", {})}}, required=("material",), free_tables=())
DILATANCY = {   # [material] dilatancy = { law = ..., ... }, by law
    "eq29": {"law": Key("string"), "beta_star": Key("number", REQUIRED),
             "eps_star": Key("number", REQUIRED)},
    "tan-psi": {"law": Key("string"), "psi_star_deg": Key("number", REQUIRED, unit="degrees"),
                "eps_star": Key("number", REQUIRED)},
    "table": {"law": Key("string"),
              "file": Key("string", REQUIRED, unit="CSV path, relative to the scene file"),
              "psi_mapping": Key("string", "tan", choices=("tan", "plane-strain"))},
}


def packaged_scenes():
    """{name: path} of the scene files shipped in the scene sub-packages."""
    return {f.stem: f for f in sorted(HERE.glob("*/*.toml"))}


def scene_path(name_or_path):
    """The TOML file of a packaged scene name, or `name_or_path` itself when it ends in .toml."""
    p = Path(name_or_path)
    shipped = packaged_scenes()
    if p.suffix != ".toml":
        p = shipped.get(str(name_or_path), HERE / f"{name_or_path}.toml")
    if not p.exists():
        raise ParameterError(f"scene = {str(name_or_path)!r} does not exist; expected a TOML file "
                             f"or one of {sorted(shipped)}"
                             f"{did_you_mean(str(name_or_path), shipped)}")
    return p


def read_text(path, what="file"):
    """The UTF-8 text of `path`; unreadable or non-UTF-8 files are named errors."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ParameterError(f"{what} {str(path)!r} cannot be read: "
                             f"{exc.strerror or exc}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{what} {path} is not UTF-8 text (byte {data[exc.start]:#04x} at "
                             f"offset {exc.start}); expected a UTF-8 file") from None


def read_toml(path, what="scene file"):
    """Parse a TOML file; syntax errors name the file, line and column."""
    try:
        return tomllib.loads(read_text(path, what))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{what} {path}: TOML syntax error: {exc}") from None


def load_scene(name_or_path, schema, model=None, overrides=None):
    """Read and check a scene against `schema`; returns (tables with defaults and "_path",
    Material).  `model` overrides material.model; `overrides`: {(table, key): (flag, value)}."""
    path = scene_path(name_or_path)
    scene = read_toml(path)
    tables = schema.resolve(scene, path, overrides)
    tables["_path"] = str(path)
    return tables, material(scene.get("material"), path, model)


def material(table, path, model=None):
    """The `Material` of a scene's [material] table: missing table, unknown keys, wrong types,
    missing keys and the dilatancy sub-table are refused here, ranges by `Material.from_dict`."""
    MATERIAL.resolve({"material": table} if table is not None else {}, path)
    table = dict(table)
    if model is not None:
        table["model"] = model
    dil = table.get("dilatancy")
    if dil is not None:
        _check_dilatancy(dil, path)
    try:
        return Material.from_dict(table, base_dir=path.parent)
    except ParameterError as exc:
        raise ParameterError(f"{path}: [material] {exc}") from None


def _check_dilatancy(dil, path):
    law = dil.get("law", "eq29")
    if law not in DILATANCY:
        raise ParameterError(f"{path}: [material] dilatancy.law = {law!r} is not allowed; expected "
                             "one of "
                             f"{', '.join(map(repr, DILATANCY))}"
                             f"{did_you_mean(str(law), DILATANCY)}")
    Schema("material", {"material.dilatancy": DILATANCY[law]}, required=(), free_tables=()).resolve(
        {"material.dilatancy": dil}, path)
    if law == "table":
        csv = Path(dil["file"])
        read_text(csv if csv.is_absolute() else path.parent / csv,
                  f"{path}: [material] dilatancy.file")
