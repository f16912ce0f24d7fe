"""The constitutive laws, pure numpy (no dolfinx, no gmsh).  The modules, each importing
only from those above it in this list::

    tensors    Mandel rows of symmetric tensors (p, q, deviator, elastic matrix)
    law        the interface a law implements: Law, LawState, Response, IsotropicElastic
    evolution  the cone's evolution laws: dilatancy β(εs) (PeakDilatancy, Eq 2.9; tables),
               residual friction μ̄(ε̇s) (ResidualFriction, Eq 2.10)
    coupling   the blocks of the return map with a gradient friction (nonlocal laws)
    return_map the cone's blocked backward-Euler kernel and consistent tangent
    granular   the paper's law, one class per model variant (MODELS), and return_map
    params     Material (parameters by name, checked; .law builds its variant),
               triaxial_calibration (paper §3)
    mises      von Mises with linear hardening (a second, small law)
    implex     IMPL-EX of a cone law;  gradient  the cone with an internal length
    driver     homogeneous material-point paths of any law (triaxial, plane_strain,
               mixed_control)
"""
from __future__ import annotations

from ..errors import ParameterError, PlaneStrainBoundWarning
from . import driver
from .driver import DriverError, mixed_control
from .evolution import NoDilatancy, PeakDilatancy, ResidualFriction, TableDilatancy, psi_to_beta
from .granular import (MODELS, GranularLaw, NoDilatancyLaw, RateDependentLaw, RateIndependentLaw,
                       return_map)
from .gradient import GradientLaw
from .implex import Implex
from .law import IsotropicElastic, Law, LawState, Response
from .mises import MisesLaw
from .params import Material, triaxial_calibration
from .return_map import APEX, CONE, ELASTIC

__all__ = ["ParameterError", "PlaneStrainBoundWarning", "PeakDilatancy", "NoDilatancy",
           "ResidualFriction", "TableDilatancy", "psi_to_beta", "MODELS", "Material",
           "triaxial_calibration", "APEX", "CONE", "ELASTIC", "return_map",
           "Implex", "driver", "DriverError", "mixed_control", "GranularLaw", "NoDilatancyLaw",
           "RateDependentLaw", "RateIndependentLaw", "IsotropicElastic", "Law", "LawState",
           "Response", "MisesLaw", "GradientLaw"]
