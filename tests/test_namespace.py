"""One namespace: `from fenics_granular import ...` gives what a script needs; the material and
step-control names load no dolfinx, the finite-element ones load it on first use (PEP 562)."""
import subprocess
import sys
from pathlib import Path

import pytest

import fenics_granular
from fenics_granular import material

ROOT = Path(__file__).resolve().parents[1]


def test_the_material_names_load_no_dolfinx():
    code = ("import sys; from fenics_granular import Law, LawState, Response, MisesLaw, Material,"
            " StepControl, ParameterError, driver, triaxial_calibration, GradientLaw, __version__;"
            " assert 'dolfinx' not in sys.modules")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_material_exports_the_law_interface():
    names = {"Law", "LawState", "Response", "MisesLaw", "IsotropicElastic", "RateDependentLaw",
             "GradientLaw"}
    assert names <= set(material.__all__)
    assert material.Law is fenics_granular.Law


@pytest.mark.dolfinx
def test_every_public_name_resolves():
    from fenics_granular import fem

    missing = [n for n in fenics_granular.__all__ if not hasattr(fenics_granular, n)]
    assert not missing
    assert fenics_granular.PlasticityProblem is fem.PlasticityProblem
    assert "force_on" in dir(fenics_granular)
    names = {"IndirectControl", "FieldWriter", "dirichlet_on", "dirichlet_at", "pressure_on",
             "force_on"}
    assert names <= set(fem.__all__)
    with pytest.raises(AttributeError, match="no attribute 'PlasticityProblme'"):
        fenics_granular.PlasticityProblme
