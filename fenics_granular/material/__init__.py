"""The constitutive model, pure numpy (no dolfinx, no gmsh).

    law        the interface a law implements: Law, LawState, Response, IsotropicElastic
    granular   the paper's law, one class per model variant (Material(...).law builds one)
    mises      von Mises with linear hardening (a second, small law)
    params     Material (parameters by name, checked), triaxial_calibration (paper §3)
    driver     homogeneous material-point paths (triaxial, plane_strain, mixed_control)
"""
from __future__ import annotations

from ..errors import ParameterError, PlaneStrainBoundWarning
from . import driver
from .driver import DriverError, mixed_control
from .granular import GranularLaw, NoDilatancyLaw, RateDependentLaw, RateIndependentLaw
from .implex import Implex
from .law import IsotropicElastic, Law, LawState, Response
from .laws import Eq29Dilatancy, NoDilatancy, ResidualFriction, TableDilatancy, psi_to_beta
from .mises import MisesLaw
from .params import MODELS, Material, triaxial_calibration
from .return_map import APEX, CONE, ELASTIC, State, Update, return_map

__all__ = ["ParameterError", "PlaneStrainBoundWarning", "Eq29Dilatancy", "NoDilatancy",
           "ResidualFriction", "TableDilatancy", "psi_to_beta", "MODELS", "Material",
           "triaxial_calibration", "APEX", "CONE", "ELASTIC", "State", "Update", "return_map",
           "Implex", "driver", "DriverError", "mixed_control", "GranularLaw", "NoDilatancyLaw",
           "RateDependentLaw", "RateIndependentLaw", "IsotropicElastic", "Law", "LawState",
           "Response", "MisesLaw"]
