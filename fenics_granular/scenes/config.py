"""Scene files: TOML with a [material] table (see `Material.from_dict`) and scene tables.

A scene name without a path (``triaxial``) means the default file shipped in this package: each
scene's sub-package holds its own (``plane_strain/plane_strain_140x40.toml``, ``slope/slope.toml``, ...)."""
from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import ParameterError
from ..material.params import Material

HERE = Path(__file__).parent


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
                             f"or one of {sorted(shipped)}")
    return p


def load_scene(name_or_path, model=None):
    """Read a scene; returns (dict of tables, Material).  `model` overrides material.model."""
    path = scene_path(name_or_path)
    with path.open("rb") as f:
        try:
            scene = tomllib.load(f)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"scene file {path}: {exc}") from None
    mat_table = dict(scene.get("material", {}))
    if model is not None:
        mat_table["model"] = model
    scene["_path"] = str(path)
    return scene, Material.from_dict(mat_table, base_dir=path.parent)


def section(scene, name, defaults):
    """Scene table `name` merged over `defaults`; unknown keys are refused by name."""
    table = dict(scene.get(name, {}))
    unknown = set(table) - set(defaults)
    if unknown:
        raise ParameterError(f"[{name}] keys {sorted(unknown)} in {scene.get('_path')} are not known; "
                             f"expected a subset of {sorted(defaults)}")
    return {**defaults, **table}
