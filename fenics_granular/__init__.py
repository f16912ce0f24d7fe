"""fenics_granular — rate-dependent dilative plasticity for granular media (Andrade et al.)
as a FEniCSx plugin.

Rooms, with one-way doors: `material` (pure numpy) ← `fem` (dolfinx/PETSc glue) ← `scenes` (one
sub-package per scene), which also use `analysis` (band, acoustic tensor) and `stepping` (step
control, checkpoint files).
"""
__version__ = "0.1.0"
