"""The constitutive model, pure numpy (no dolfinx, no gmsh)."""
from __future__ import annotations

from ..errors import ParameterError, PlaneStrainBoundWarning
from .implex import Implex
from .laws import Eq29Dilatancy, NoDilatancy, ResidualFriction, TableDilatancy, psi_to_beta
from .params import MODELS, Material, triaxial_calibration
from .return_map import APEX, CONE, ELASTIC, State, Update, return_map

__all__ = ["ParameterError", "PlaneStrainBoundWarning", "Eq29Dilatancy", "NoDilatancy",
           "ResidualFriction", "TableDilatancy", "psi_to_beta", "MODELS", "Material",
           "triaxial_calibration", "APEX", "CONE", "ELASTIC", "State", "Update", "return_map", "Implex"]
