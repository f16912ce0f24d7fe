"""The package's import graph at run time (read from the source with `ast`, nothing imported): one-way
layers — material (numpy) below fem (dolfinx glue) below the scene rooms below studies and the
CLI — and no cycle between modules."""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "fenics_granular"
# layer of a module: what it may import from the package is its own layer and those below
LAYERS = {"errors": 0, "files": 0, "tables": 0, "plots": 0, "blas": 0, "memory": 0, "gmsh_algorithms": 0,
          "material": 1, "analysis": 1, "stepping": 1,
          "fem": 2,
          "scenes": 3,
          "studies": 4, "bench": 4, "bench_material": 4, "bench_peers": 4,
          "bench_peers_worker": 4, "cli": 5, "__main__": 5, "__init__": 5}


def module_name(path):
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _runtime_nodes(tree):
    """Every node of `tree` except the bodies of `if TYPE_CHECKING:` (imports for type hints
    only, never executed)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            guarded = isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test)
            stack.extend(child.orelse if guarded else [child])


def imports(path):
    """Package modules that `path` imports when it runs, at any level (relative imports
    resolved; type-checking-only imports left out)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in _runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("fenics_granular")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("fenics_granular"):
                target = node.module
            else:
                continue
            if node.module:                          # `from . import x` imports x, not "."
                found.add(target)
            # `from . import x` / `from .pkg import mod`: x may be a module itself
            found |= {f"{target}.{a.name}" for a in node.names}
    return found


def graph():
    modules = {module_name(p): p for p in PKG.rglob("*.py")}
    # an edge to a module's own package is no edge: that package is the one being imported
    return {m: {t for t in imports(p) if t in modules and not (m + ".").startswith(t + ".")}
            for m, p in modules.items()}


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


@pytest.mark.parametrize("room", ["plane_strain", "triaxial", "slope", "calibration"])
def test_a_scene_room_imports_no_other_room(room):
    rooms = {"plane_strain", "triaxial", "slope", "calibration"} - {room}
    g = graph()
    mine = [m for m in g if m.startswith(f"fenics_granular.scenes.{room}")]
    crossing = [(m, t) for m in mine for t in g[m] if any(t.startswith(f"fenics_granular.scenes.{r}") for r in rooms)]
    assert mine and not crossing, crossing


def test_no_import_cycle():
    g, state, cycle = graph(), {}, []

    def visit(m, path):
        state[m] = "open"
        for t in sorted(g[m]):
            if state.get(t) == "open":
                cycle.append(path[path.index(t):] + [t])
            elif t not in state:
                visit(t, path + [t])
        state[m] = "done"

    for m in sorted(g):
        if m not in state:
            visit(m, [m])
    assert not cycle, cycle
