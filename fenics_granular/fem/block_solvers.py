"""Linear solvers for the [u, ε̄] block tangent of a nonlocal problem (`nonlocal_field`):
MUMPS LU, GMRES with algebraic multigrid on the whole block matrix, and GMRES with a block
Gauss-Seidel field split, each a `BlockSolver` built by name from `SOLVERS`.

Why these, and their settings (docs/benchmarks.md has the measurements):

- The Krylov methods are GMRES with right preconditioning, so that ``ksp_rtol`` bounds the true
  residual ‖b − A x‖ <= rtol ‖b‖ (left preconditioning would bound the preconditioned one) and
  a Newton step solved so is an inexact Newton step of forcing term rtol.
- The u rows of the block matrix are interleaved (x, y) per node and the field's rows follow
  them on each rank; the matrix has block size 1, so monolithic AMG aggregates scalar rows.
  Its near-null space: the rigid-body modes padded with zeros on the field (``gamg``), and
  with the constant on the field's rows beside them (``gamg-field``): the field's operator
  c (M + ℓ²K) is a Laplacian plus a mass, whose smooth error is the constant; without it in
  the coarse space the field's rows are only smoothed, which is enough while the mass term
  dominates (h >~ ℓ) and not once ℓ²/h² is large.  Both fail in the band all the same
  (measured at 2 and 1 mm, docs/benchmarks.md): there a field row's coupling to u,
  c ∫ w (∂εs/∂ε)·ε(δu), is ~500 times its diagonal, so point smoothers and strength-of-
  connection tests on the scalar rows see the wrong operator.
- ``fieldsplit``: the u block by GAMG (block size 2, the rigid modes on its index set), then
  the field block by BoomerAMG, multiplicatively (block Gauss-Seidel with the coupling
  J_eu); each block one V-cycle.  The u block alone is an elasticity-like operator, where
  GAMG with rigid modes is the standard tool; the field block is a scalar Helmholtz operator,
  where BoomerAMG is.
- ``hypre``: BoomerAMG on the whole matrix, scalar and without the near-null space: PCHYPRE
  hands a matrix's near-null space to BoomerAMG as interpolation vectors, which at block size
  1 crashed in the set-up (segmentation fault, PETSc 3.18.5 + hypre 2.26, Debian 12), so it is
  taken off the matrix while this solver lives.  On the u block (``fieldsplit-hypre``, block
  size 2) the rigid modes are used that way.
"""
from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

from petsc4py import PETSc

from ..errors import require
from .nonlocal_field import padded_modes
from .petsc_options import GAMG_DEFAULTS as _CHEBYSHEV   # the widened eigenvalue estimate
from .solver_setup import rigid_body_modes

if TYPE_CHECKING:
    import dolfinx.fem

RTOL = 1e-8
RESTART = 100       # GMRES vectors kept: iterations below it never restart
MAX_IT = 1000       # a preconditioner that needs more is of no use here
_SPLIT = {"pc_type": "fieldsplit", "pc_fieldsplit_type": "multiplicative",
          "fieldsplit_u_ksp_type": "preonly", "fieldsplit_e_ksp_type": "preonly",
          "fieldsplit_e_pc_type": "hypre", "fieldsplit_e_pc_hypre_type": "boomeramg"}
SOLVERS = {      # in the order of block_solver_names.NAMES (tests/test_bench_tangent.py)
    "mumps": ("MUMPS LU (the default)",
              {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}),
    "gamg": ("GMRES + GAMG, rigid modes padded with 0 on eps_bar", {"pc_type": "gamg",
                                                                    **_CHEBYSHEV}),
    "gamg-field": ("GMRES + GAMG, rigid modes + constant eps_bar", {"pc_type": "gamg",
                                                                    **_CHEBYSHEV}),
    "hypre": ("GMRES + BoomerAMG (hypre)", {"pc_type": "hypre", "pc_hypre_type": "boomeramg"}),
    "fieldsplit": ("GMRES + fieldsplit mult.: u GAMG, eps_bar BoomerAMG",
                   {**_SPLIT, "fieldsplit_u_pc_type": "gamg",
                    **{"fieldsplit_u_" + k: v for k, v in _CHEBYSHEV.items()}}),
    "fieldsplit-hypre": ("GMRES + fieldsplit mult.: u BoomerAMG (2 functions), eps_bar BoomerAMG",
                         {**_SPLIT, "fieldsplit_u_pc_type": "hypre",
                          "fieldsplit_u_pc_hypre_type": "boomeramg"}),
}
_prefixes = itertools.count()


def krylov_options(rtol: float = RTOL, restart: int = RESTART) -> dict[str, str | float]:
    """GMRES, right-preconditioned (the true residual is tested), to ‖b − Ax‖ <= rtol ‖b‖;
    Gram-Schmidt refined when needed: without, the Krylov basis lost orthogonality under
    BoomerAMG (16 mm: "converged" at a true residual 3.2 rtol; 82 iterations to rtol with)."""
    return {"ksp_type": "gmres", "ksp_pc_side": "right", "ksp_gmres_restart": restart,
            "ksp_gmres_cgs_refinement_type": "refine_ifneeded",
            "ksp_rtol": rtol, "ksp_atol": 0.0, "ksp_max_it": MAX_IT}


def solver_options(name: str, rtol: float = RTOL,
                   restart: int = RESTART) -> dict[str, str | float]:
    """The PETSc options of SOLVERS[name] (the Krylov ones of `krylov_options` beside a
    preconditioner); refused by name for an unknown solver or rtol outside (0, 1)."""
    require("solver", name, name in SOLVERS, f"one of {sorted(SOLVERS)}")
    require("ksp_rtol", rtol, 0 < rtol < 1, "in (0, 1)")
    options = dict(SOLVERS[name][1])
    return options if name == "mumps" else {**krylov_options(rtol, restart), **options}


def attach(ksp: PETSc.KSP, name: str, A: PETSc.Mat, V: dolfinx.fem.FunctionSpace
           ) -> tuple[PETSc.NullSpace | None, tuple[PETSc.IS, ...]]:
    """What SOLVERS[name] needs beyond its options, on a `ksp` already configured with them
    (before its first set-up) and its block matrix `A` of [u, field]: the near-null space
    (``gamg-field``: with the constant field; ``hypre``: none), the split's index sets
    (``fieldsplit*``).  Returns (A's own near-null space, to put back when done; the index
    sets, to destroy then)."""
    n_u = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
    require("A", f"a {A.getSize()[0]}-row matrix", A.getSize()[0] > n_u,
            f"the block matrix of [u, field] (more rows than u's {n_u} dofs)")
    modes, sets = A.getNearNullSpace(), ()
    if name == "gamg-field":
        rigid = rigid_body_modes(V)
        A.setNearNullSpace(padded_modes(rigid, A.createVecLeft(), field_constant=True))
    elif name == "hypre":
        A.setNearNullSpace(PETSc.NullSpace())      # none (a NULL handle)
    elif name.startswith("fieldsplit"):
        sets = _split(ksp, A, V)
    return modes, sets


def _split(ksp, A, V):
    """The two index sets (this rank's u rows, then its field rows), u's with block size 2
    and the rigid modes as its near-null space (PCFieldSplit hands it to the sub-matrix)."""
    r0, r1 = A.getOwnershipRange()
    n_u, comm = V.dofmap.index_map.size_local * V.dofmap.index_map_bs, A.getComm()
    is_u = PETSc.IS().createStride(n_u, r0, 1, comm=comm)
    is_u.setBlockSize(V.dofmap.index_map_bs)
    is_u.compose("nearnullspace", rigid_body_modes(V))
    is_e = PETSc.IS().createStride(r1 - r0 - n_u, r0 + n_u, 1, comm=comm)
    ksp.getPC().setFieldSplitIS(("u", is_u), ("e", is_e))
    return is_u, is_e


class BlockSolver:
    """A KSP of the block matrix `A` of [u, field] (a nonlocal problem's `jacobian`; `V` the
    displacement space) configured as SOLVERS[name], its options under a prefix of its own kept
    in the database until `destroy` (GAMG, hypre and the split's inner solvers read theirs at
    every set-up).  `ksp` may go to the problem's SNES (`problem.snes.setKSP`) for a Newton
    solve with it; a problem can also own one (`PlasticityProblem(linear_solver=name)`)."""

    def __init__(self, name: str, A: PETSc.Mat, V: dolfinx.fem.FunctionSpace,
                 rtol: float = RTOL, restart: int = RESTART) -> None:
        self.options = solver_options(name, rtol, restart)
        self.name, self.V, self.A = name, V, A
        self.prefix = f"fgblock{next(_prefixes)}_"
        db = PETSc.Options()
        for k, v in self.options.items():
            db[self.prefix + k] = v
        self.ksp = PETSc.KSP().create(A.getComm())
        self.ksp.setOptionsPrefix(self.prefix)
        self.ksp.setFromOptions()
        self._modes, self._is = attach(self.ksp, name, A, V)

    def set_up(self) -> None:
        """`ksp.setUp()` with the operator set, and the split's inner solvers' (PETSc would
        set those up at the first application, i.e. inside the solve)."""
        self.ksp.setOperators(self.A)
        self.ksp.setUp()
        if self.name.startswith("fieldsplit"):
            for sub in self.ksp.getPC().getFieldSplitSubKSP():
                sub.setUp()

    def destroy(self) -> None:
        """Free the KSP, put A's near-null space back, drop the options."""
        if self._modes is not None:
            self.A.setNearNullSpace(self._modes)
        self.ksp.destroy()
        for s in self._is:
            s.destroy()
        db = PETSc.Options()
        for k in self.options:
            db.delValue(self.prefix + k)
