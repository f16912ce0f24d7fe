"""The package's import graph (read from the source with `ast`, nothing imported): one-way
layers — material (numpy) below fem (dolfinx glue) below the scene packages below studies and
the CLI — and no cycle between modules.

Every import counts: at module level, in function bodies and in `if TYPE_CHECKING:` bodies.
A type-only import runs in no program, but it still says that one module needs the other's
names, so a circle through it is a circle a reader has to untangle."""
import ast
import shutil
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "fenics_granular"
# layer of a module: what it may import from the package is its own layer and those below
LAYERS = {"errors": 0, "files": 0, "tables": 0, "plots": 0, "blas": 0, "memory": 0,
          "gmsh_algorithms": 0, "block_solver_names": 0,
          "material": 1, "analysis": 1, "stepping": 1,
          "fem": 2,
          "scenes": 3,
          "studies": 4, "bench": 4, "bench_material": 4, "bench_peers": 4,
          "bench_peers_worker": 4, "bench_tangent": 4, "cli": 5, "__main__": 5, "__init__": 5}
SCENES = ["plane_strain", "triaxial", "slope", "calibration"]


def module_name(path, pkg=PKG):
    parts = path.relative_to(pkg.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path, pkg=PKG):
    """Package modules that `path` imports, at any level and in any body (relative imports
    resolved)."""
    name = module_name(path, pkg)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith(pkg.name)}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith(pkg.name):
                target = node.module
            else:
                continue
            if node.module:                          # `from . import x` imports x, not "."
                found.add(target)
            # `from . import x` / `from .pkg import mod`: x may be a module itself
            found |= {f"{target}.{a.name}" for a in node.names}
    return found


def graph(pkg=PKG):
    """module -> the package modules it imports, for every module under the folder `pkg`."""
    modules = {module_name(p, pkg): p for p in pkg.rglob("*.py")}
    # an edge to a module's own package is no edge: that package is the one being imported
    return {m: {t for t in imports(p, pkg) if t in modules and not (m + ".").startswith(t + ".")}
            for m, p in modules.items()}


def circles(g):
    """The strongly connected groups of more than one module in the graph `g` (Tarjan), each
    sorted: every module of a group reaches every other one through imports."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(m):
        index[m] = low[m] = len(index)
        stack.append(m)
        on_stack.add(m)
        for t in sorted(g[m]):
            if t not in index:
                visit(t)
                low[m] = min(low[m], low[t])
            elif t in on_stack:
                low[m] = min(low[m], index[t])
        if low[m] == index[m]:
            group = []
            while not group or group[-1] != m:
                group.append(stack.pop())
                on_stack.discard(group[-1])
            if len(group) > 1:
                found.append(sorted(group))

    for m in sorted(g):
        if m not in index:
            visit(m)
    return sorted(found)


def layer(module):
    top = module.split(".")[1] if "." in module else "__init__"
    return LAYERS[top]


def test_every_top_level_module_has_a_layer():
    tops = {p.stem if p.is_file() else p.name for p in PKG.iterdir()
            if (p.suffix == ".py") or (p.is_dir() and (p / "__init__.py").exists())}
    assert tops <= set(LAYERS), tops - set(LAYERS)


def test_layers_import_only_downwards():
    up = [(m, t) for m, targets in graph().items() for t in targets
          if layer(t) > layer(m) and not m.endswith("__init__") and m != "fenics_granular"]
    assert not up, up


@pytest.mark.parametrize("scene", SCENES)
def test_a_scene_package_imports_no_other_scene_package(scene):
    others = [f"fenics_granular.scenes.{s}" for s in SCENES if s != scene]
    g = graph()
    mine = [m for m in g if m.startswith(f"fenics_granular.scenes.{scene}")]
    crossing = [(m, t) for m in mine for t in g[m] if t.startswith(tuple(others))]
    assert mine and not crossing, crossing


def test_no_import_cycle():
    g = graph()
    found = circles(g)
    # each circle with the imports inside it: the edges to cut
    inside = ["\n".join(f"  {m} -> {', '.join(sorted(g[m] & set(group)))}" for m in group)
              for group in found]
    assert not found, "modules that reach each other through imports:\n" + "\n\n".join(inside)


# how a planted import is guarded: the two kinds of import that never run at import time
PLANTED = {
    "type-only": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .{0} import {1}\n",
    "function-local": "def _planted():\n    from .{0} import {1}\n    return {1}\n",
}


@pytest.mark.parametrize("kind", sorted(PLANTED))
def test_the_cycle_check_sees_a_planted_cycle(tmp_path, kind):
    """errors and files import nothing of the package; a planted import each way between them,
    of one kind, closes a circle that `circles` reports (and the layer check sees the edges)."""
    pkg = tmp_path / PKG.name
    shutil.copytree(PKG, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    pair = {"fenics_granular.errors", "fenics_granular.files"}
    assert not any(pair <= set(group) for group in circles(graph(pkg)))
    for module, other, name in [("errors", "files", "locked"), ("files", "errors", "Error")]:
        path = pkg / f"{module}.py"
        path.write_text(path.read_text(encoding="utf-8") + "\n" + PLANTED[kind].format(other, name),
                        encoding="utf-8")
    g = graph(pkg)
    assert "fenics_granular.files" in g["fenics_granular.errors"]
    assert "fenics_granular.errors" in g["fenics_granular.files"]
    assert any(pair <= set(group) for group in circles(g)), circles(g)
