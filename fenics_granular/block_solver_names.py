"""The linear solvers of the [u, ε̄] block tangent by name (no imports: a scene's set-up and the
bench's command line validate a name without loading PETSc; `fem.block_solvers.SOLVERS` defines
them, in this order, and a test holds the two together)."""

NAMES = ("mumps", "gamg", "gamg-field", "hypre", "fieldsplit", "fieldsplit-hypre")
