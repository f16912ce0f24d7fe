"""Sphinx configuration of the fenics_granular docs: `make docs` (sphinx-build docs docs/_build/html).

Built from Debian's python3-sphinx and python3-myst-parser. The demos are percent-format
scripts; `demo_pages` turns each into a MyST page under docs/demos/, as dolfinx's docs render
their demos, and `api_pages` writes one reference page per sub-package under docs/api/ with
every module found in it (so a new module is documented without editing a list). Both are
generated before the build reads its sources and git-ignored.
"""
import ast
import importlib
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))

import fenics_granular  # noqa: E402

project = "fenics_granular"
author = "the fenics_granular developers"
copyright = "2026, the fenics_granular developers"
version = release = fenics_granular.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "figures"]
myst_heading_anchors = 3
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = True
html_theme = "alabaster"
html_static_path = []


def percent_to_myst(source: str, name: str) -> str:
    """A percent-format script (`# %%` code cells, `# %% [markdown]` prose cells) as MyST; a
    plain script becomes its docstring and its code under the script's name."""
    if "# %%" not in source:
        doc = ast.get_docstring(ast.parse(source)) or ""
        return f"# demos/{name}.py\n\n{doc}\n\n```python\n{source.rstrip()}\n```\n"
    lines = source.splitlines()
    if lines and lines[0].startswith("# ---"):          # the jupytext header
        end = next(i for i in range(1, len(lines)) if lines[i].startswith("# ---"))
        lines = lines[end + 1:]
    cells, kind, body = [], None, []
    for line in lines + ["# %%"]:
        if line.startswith("# %%"):
            if kind is not None:
                cells.append((kind, body))
            kind, body = ("markdown" if "[markdown]" in line else "code"), []
        else:
            body.append(line)
    out = []
    for kind, body in cells:
        text = "\n".join(body).strip("\n")
        if not text.strip():
            continue
        if kind == "markdown":
            out.append("\n".join(line[2:] if line.startswith("# ") else line.lstrip("#")
                                 for line in text.splitlines()))
        else:
            out.append(f"```python\n{text}\n```")
    out.append(f"The script: `demos/{name}.py` (`python3 demos/{name}.py`, or under `mpirun -n 2`).")
    return "\n\n".join(out) + "\n"


def demo_pages(app) -> None:
    """Write docs/demos/<name>.md for every demos/*.py (only when its text changed)."""
    target = DOCS / "demos"
    target.mkdir(exist_ok=True)
    for script in sorted((ROOT / "demos").glob("*.py")):
        text = percent_to_myst(script.read_text(encoding="utf-8"), script.stem)
        write_if_changed(target / f"{script.stem}.md", text)


# the plugin's sub-packages in the reference, with a line on what each is
PACKAGES = {"material": "the constitutive model, pure numpy",
            "fem": "the dolfinx/PETSc glue: PlasticityProblem and its friends",
            "analysis": "band detection, the acoustic tensor, the nucleating band",
            "stepping": "step control and checkpoint files"}


def write_if_changed(page: Path, text: str) -> None:
    """Rewrite `page` only when its text changed (keeps Sphinx's incremental build)."""
    if not page.exists() or page.read_text(encoding="utf-8") != text:
        page.write_text(text, encoding="utf-8")


def api_pages(app) -> None:
    """docs/api/<package>.rst for every entry of PACKAGES, and docs/api/index.rst with the
    top-level namespace's names (when it exports any) linked to where they are documented."""
    target = DOCS / "api"
    target.mkdir(exist_ok=True)
    index = ["API reference", "=============", ""]
    top = getattr(fenics_granular, "__all__", [])
    if top:
        index += ["``from fenics_granular import ...`` gives:", ""]
        for name in top:
            obj = getattr(fenics_granular, name)
            where = getattr(obj, "__module__", "fenics_granular")
            index.append(f"- :py:obj:`{name} <{where}.{name}>`")
        index.append("")
    index += [".. toctree::", "   :maxdepth: 2", ""] + [f"   {name}" for name in PACKAGES]
    write_if_changed(target / "index.rst", "\n".join(index) + "\n")
    for name, what in PACKAGES.items():
        package = importlib.import_module(f"fenics_granular.{name}")
        modules = sorted(p.stem for p in Path(package.__file__).parent.glob("*.py")
                         if not p.stem.startswith("_"))
        title = f"fenics_granular.{name}: {what}"
        lines = [title, "=" * len(title), "", f".. automodule:: fenics_granular.{name}",
                 "   :no-members:", ""]
        for module in modules:
            full = f"fenics_granular.{name}.{module}"
            lines += [full, "-" * len(full), "", f".. automodule:: {full}", ""]
        write_if_changed(target / f"{name}.rst", "\n".join(lines) + "\n")


def setup(app):
    app.connect("builder-inited", demo_pages)
    app.connect("builder-inited", api_pages)
