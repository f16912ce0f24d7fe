"""The documentation: Sphinx builds it with warnings as errors (the API reference of material,
fem, analysis and stepping, the demos as pages, the guide pages), the README's code walk runs,
every public function and method of `material` and `fem` has a docstring, and every relative
link of the guide's Markdown files points at a file that exists."""
import ast
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", ROOT / "CHANGELOG.md",
         ROOT / "docker" / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
# linked from CONTRIBUTING.md, written with the test-suite work on another branch
PENDING = {ROOT / "docs" / "testing.md"}


def test_sphinx_builds_the_docs_without_a_warning(tmp_path):
    missing = [m for m in ("sphinx", "myst_parser") if importlib.util.find_spec(m) is None]
    if missing:
        pytest.skip(f"{', '.join(missing)} not importable: apt-get install python3-sphinx "
                    "python3-myst-parser (scripts/setup.sh does)")
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q",
                           "-E", "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"),
                           str(tmp_path / "html")], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    html = tmp_path / "html"
    assert (html / "api" / "fem.html").exists() and (html / "demos" / "compression_api.html").exists()
    assert "PlasticityProblem" in (html / "api" / "fem.html").read_text(encoding="utf-8")


def walk_code():
    """The python block of the README's section "The plugin API in one walk"."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## The plugin API in one walk", 1)[1].split("\n## ", 1)[0]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


@pytest.mark.dolfinx
def test_the_readme_code_walk_runs(tmp_path):
    import fenics_granular
    code = walk_code()
    if "from fenics_granular import" in code and not hasattr(fenics_granular, "__all__"):
        pytest.skip("the README imports from the one namespace `fenics_granular`, which this "
                    "checkout does not export yet (it comes with the surface-api work)")
    script = tmp_path / "walk.py"
    script.write_text(f"import sys\nsys.path.insert(0, {str(ROOT)!r})\n{code}", encoding="utf-8")
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "eps_a = 0.050" in proc.stdout, proc.stdout
    assert (tmp_path / "walk-output" / "eps_s.xdmf").exists()


def public_defs(path):
    """(name, node) of the public functions and classes of a module and of their methods."""
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
            yield node.name, node
            if isinstance(node, ast.ClassDef):
                for sub in node.body:
                    setter = any(isinstance(d, ast.Attribute) and d.attr == "setter"
                                 for d in getattr(sub, "decorator_list", []))
                    if isinstance(sub, ast.FunctionDef) and not sub.name.startswith("_") \
                            and not setter:
                        yield f"{node.name}.{sub.name}", sub


def test_every_public_function_of_material_and_fem_has_a_docstring():
    missing = [f"{path.relative_to(ROOT)}: {name}"
               for package in ("material", "fem")
               for path in sorted((ROOT / "fenics_granular" / package).glob("*.py"))
               for name, node in public_defs(path) if ast.get_docstring(node) is None]
    assert not missing, "\n".join(missing)


def test_every_relative_link_of_the_guide_exists():
    broken = []
    for page in PAGES:
        text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not path.exists() and path not in PENDING:
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert not broken, "\n".join(broken)


def test_every_figure_is_shown_somewhere():
    text = "".join(page.read_text(encoding="utf-8") for page in PAGES)
    unused = [f.name for f in sorted((ROOT / "docs" / "figures").glob("*.png"))
              if f"figures/{f.name}" not in text]
    assert not unused, unused
