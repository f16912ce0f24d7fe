"""dolfinx/PETSc glue: the material law as a FEniCSx plugin (imports dolfinx).

    mesh          gmsh samples, physical groups, weak-zone cells
    quadrature    Gauss-point rule, Expression evaluation, exact cell averages
    constitutive  the return map per material zone, stress/tangent into quadrature functions
    problem       PlasticityProblem: forms, SNES, commit/reject, reaction
    checkpoint    exact checkpoint/restore of a committed step
    boundary      platens and lateral pressure of a compression sample
    snes          PETSc options and near-nullspace
    output        DG0 Functions, XDMF (one field per file)
    compat        every dolfinx 0.5 ↔ 0.9 difference
"""
from .boundary import Platens, lateral_pressure, platen_bcs
from .mesh import (BODY, BOTTOM, LEFT, RIGHT, TOP, Box, Disc, Sample, cells_in_disc, msh_sample,
                   rectangle_sample)
from .problem import PlasticityProblem, StepResult, displacement_space, mandel_strain
from .quadrature import QuadratureRule, default_degree

__all__ = ["Platens", "lateral_pressure", "platen_bcs",
           "BODY", "BOTTOM", "LEFT", "RIGHT", "TOP", "Box", "Disc", "Sample", "cells_in_disc",
           "msh_sample", "rectangle_sample", "PlasticityProblem", "StepResult",
           "displacement_space", "mandel_strain", "QuadratureRule", "default_degree"]
