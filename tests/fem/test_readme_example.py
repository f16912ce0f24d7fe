"""The plugin example of the README (also in the `fenics_granular.fem.problem` docstring)
runs as written and gives the material-point answer (its sample deforms homogeneously)."""
import textwrap
from pathlib import Path

import numpy as np
import pytest

import fenics_granular.fem.problem as problem_module
from fenics_granular.material import driver, triaxial_calibration

pytestmark = pytest.mark.dolfinx


README = Path(__file__).resolve().parents[2] / "README.md"


def example_source():
    """The README's ```python block under "## Plugin API"."""
    text = README.read_text().split("## Plugin API", 1)[1]
    return text.split("```python\n", 1)[1].split("```", 1)[0]


def test_readme_example_is_the_docstring_example():
    doc = problem_module.__doc__.split("::\n\n", 1)[1]
    lines = []
    for line in doc.splitlines():
        if line and not line.startswith("    "):
            break
        lines.append(line)
    assert textwrap.dedent("\n".join(lines)).strip() == example_source().strip()


def test_plugin_example_runs_and_is_right():
    code = example_source()
    assert "PlasticityProblem(" in code and "problem.solve(" in code
    scope = {}
    exec(compile(code, "problem-docstring-example", "exec"), scope)
    assert scope["result"].converged and scope["step"] == 10
    height, n = scope["sample"].height, 10
    rate = 1e-4 / height                                # the example moves the top 0.1 mm per 1 s
    ref = driver.plane_strain(triaxial_calibration(), sigma_lateral=-105e3, sigma_axial0=-210e3,
                              axial_rate=rate, axial_strain=n * rate, n_steps=n)
    assert abs(scope["axial_stress"] - ref["stress"][-1, 1]) <= 1e-8 * abs(ref["stress"][-1, 1])
    fields = scope["fields"]
    assert set(fields) >= {"eps_s", "rate", "mu_bar", "beta", "p", "q", "regime"}
    eps_s = fields["eps_s"].x.array
    assert np.allclose(eps_s, ref["eps_s"][-1], rtol=1e-8) and ref["eps_s"][-1] > 0
