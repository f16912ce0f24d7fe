"""dolfinx/PETSc glue: any `material.law.Law` as a FEniCSx plugin (imports dolfinx).

    equations      the fields, forms and one evaluation (u → strain → laws → σ, tangent); reactions
    problem        PlasticityProblem: the load step on them — SNES, predictor, solve/commit/reject
    committed_step the problem's committed step as arrays: checkpoint, restore on any partition
    constitutive   laws bound to cells (zones), stress/tangent into quadrature functions
    inputs         what the problem refuses by name: non-2D meshes, loads, inadmissible stress
    predictor      the boundary data, so that a step's initial guess follows the loading
    control        IndirectControl: a load parameter solved for (snap-backs), u or [u, ε̄]
    restart_rows   a committed step's rows keyed by position, restored on any partition
    mesh           generic meshing: TaggedMesh, gmsh (rectangle, your own geometry), tags
    partition      the reproducible cell partition of a mesh built on one rank
    nonlocal_field the ε̄ field of a nonlocal law: its rows and the block Jacobian
    compression    the compression test: refinement zones, weak disc, platens, lateral pressure
    quadrature     Gauss-point rule, Expression evaluation, exact cell averages
    boundaries     any part of the boundary: locate, hold (Dirichlet), load (traction), force on it
    solver_setup   SNES/KSP set-up, near-nullspace, the rigid-body check of the Dirichlet data
    block_solvers  MUMPS, AMG and field-split KSPs of the [u, ε̄] block tangent (linear_solver=)
    petsc_options  PETSc options: defaults, merging, argv, the opt-in spell check of their names
    output         DG0 Functions, XDMF (one field per file)
    compat         every dolfinx 0.5 ↔ 0.9 difference

The helpers take data (arrays, spaces, rules), not the problem: only `PlasticityProblem` calls
them, and `control` and the scenes use its public surface.  The narrated demos in demos/ show
the API at work.
"""
from __future__ import annotations

from .boundaries import (boundary_facets, boundary_measure, dirichlet_at, dirichlet_on, force_on,
                         pressure_on, traction_on)
from .compression import Box, Disc, Platens, cells_in_disc, lateral_pressure, platen_bcs
from .control import IndirectControl
from .equations import displacement_space, mandel_strain
from .mesh import (BODY, BOTTOM, LEFT, RIGHT, TOP, TaggedMesh, from_gmsh, msh_sample,
                   rectangle_sample)
from .output import FieldWriter, cell_averages
from .problem import PlasticityProblem, StepResult
from .quadrature import QuadratureRule, default_degree

__all__ = ["boundary_facets", "boundary_measure", "dirichlet_at", "dirichlet_on", "force_on",
           "pressure_on", "traction_on", "IndirectControl", "FieldWriter", "cell_averages",
           "Platens", "lateral_pressure", "platen_bcs",
           "BODY", "BOTTOM", "LEFT", "RIGHT", "TOP", "Box", "Disc", "TaggedMesh", "cells_in_disc",
           "from_gmsh", "msh_sample", "rectangle_sample", "PlasticityProblem", "StepResult",
           "displacement_space", "mandel_strain", "QuadratureRule", "default_degree"]
