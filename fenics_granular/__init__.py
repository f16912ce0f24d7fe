"""fenics_granular — rate-dependent dilative plasticity for granular media (Andrade et al.)
as a FEniCSx plugin.

Rooms, with one-way doors: `material` (pure numpy) ← `fem` (dolfinx/PETSc glue) ← `scenes`.
"""
__version__ = "0.1.0"
