"""fenics_granular — rate-dependent dilative plasticity for granular media (Andrade et al.)
as a FEniCSx plugin.

Everything a script of your own needs comes from here::

    from fenics_granular import (PlasticityProblem, displacement_space, from_gmsh, boundary_facets,
                                 dirichlet_on, pressure_on, force_on, Law, IsotropicElastic,
                                 Response, StepControl, triaxial_calibration)

The material names (laws, parameters, the material-point driver) and the step control need
only numpy; the finite-element names (`fenics_granular.fem`) load dolfinx on first use, so
``import fenics_granular`` stays cheap and works without dolfinx.  The same names are in the
sub-packages: `fenics_granular.material`, `fenics_granular.fem`, `fenics_granular.stepping`.

Layers, each importing only from those below it: `material` (pure numpy) ← `fem` (dolfinx/PETSc
glue) ← `scenes` (one scene package per scene), which also use `analysis` (band, acoustic
tensor) and `stepping` (step control, restart files).
"""
import importlib

__version__ = "0.1.0"

_MATERIAL = ("Material", "triaxial_calibration", "MODELS", "Law", "LawState", "Response",
             "IsotropicElastic", "MisesLaw", "GranularLaw", "RateDependentLaw",
             "RateIndependentLaw", "NoDilatancyLaw", "Implex", "GradientLaw", "PeakDilatancy",
             "NoDilatancy", "ResidualFriction", "TableDilatancy", "psi_to_beta", "driver",
             "mixed_control", "DriverError")
_FEM = ("PlasticityProblem", "StepResult", "displacement_space", "TaggedMesh", "Disc", "Box",
        "rectangle_sample", "from_gmsh", "msh_sample", "cells_in_disc", "BODY", "BOTTOM", "TOP",
        "LEFT", "RIGHT", "Platens", "platen_bcs", "lateral_pressure", "boundary_facets",
        "dirichlet_on", "dirichlet_at", "traction_on", "pressure_on", "boundary_measure",
        "force_on", "IndirectControl", "FieldWriter", "cell_averages")
_STEPPING = ("StepControl", "SteppingError", "advance")
_ERRORS = ("ParameterError",)
_HOME = {**dict.fromkeys(_MATERIAL, "material"), **dict.fromkeys(_FEM, "fem"),
         **dict.fromkeys(_STEPPING, "stepping"), **dict.fromkeys(_ERRORS, "errors")}

__all__ = ["__version__", *_HOME]


def __getattr__(name):
    """The public names, imported from their sub-package on first use (PEP 562)."""
    if name not in _HOME:
        raise AttributeError(f"module 'fenics_granular' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_HOME))
