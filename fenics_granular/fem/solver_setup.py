"""PETSc solvers of a problem: the SNES and KSP set-up, the rigid-body near-nullspace and the
check that the Dirichlet data fix it, and the names of converged reasons.

Defaults: Newton with a full step (``newtonls`` + ``basic`` line search), direct LU by MUMPS,
``snes_rtol`` 1e-10; their options (merging, prefixes, the opt-in spell check) are in
`fem.petsc_options`.

GMRES + GAMG: ``{"ksp_type": "gmres", "pc_type": "gamg", "ksp_rtol": 1e-12}``.  The rigid-body
modes are always attached as near-nullspace; with GAMG the default Chebyshev smoother met an
indefinite preconditioner on plastic tangents (platform notes), so its eigenvalue estimate is
widened (`petsc_options.GAMG_DEFAULTS`) unless the user sets it.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from petsc4py import PETSc

from ..errors import ParameterError
from . import compat
from .petsc_options import configure

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from mpi4py import MPI

    import dolfinx.fem

    Options = Mapping[str, str | float | bool]


def create_snes(comm: MPI.Comm, options: Options, prefix: str | None = None,
                check_spelling: bool = False) -> PETSc.SNES:
    """A SNES with its own options prefix, configured from `options` (dict); check_spelling:
    warn of near misses among the option names (`petsc_options`)."""
    snes = PETSc.SNES().create(comm)
    configure(snes, options, prefix, lambda: snes.getKSP().setFromOptions(), check_spelling)
    snes.setErrorIfNotConverged(False)
    return snes


def create_ksp(comm: MPI.Comm, options: Options, prefix: str | None = None,
               check_spelling: bool = False) -> PETSc.KSP:
    """A KSP configured from the ``ksp_``, ``pc_``, ``mat_`` and ``mg_`` entries of `options`
    (e.g. for a linear reference solve with the same solver as the Newton iterations)."""
    ksp = PETSc.KSP().create(comm)
    configure(ksp, {k: v for k, v in options.items() if not k.startswith("snes_")}, prefix,
              check_spelling=check_spelling)
    return ksp


def rigid_body_modes(V: dolfinx.fem.FunctionSpace) -> PETSc.NullSpace:
    """Near-nullspace of 2D elasticity: translations in x and y and the rotation (−y, x)."""
    import dolfinx.fem

    x = V.tabulate_dof_coordinates()
    bs = V.dofmap.index_map_bs
    vecs = []
    for mode in range(3):
        f = dolfinx.fem.Function(V)
        a = f.x.array.reshape(-1, bs)
        if mode < 2:
            a[:, mode] = 1.0
        else:
            a[:, 0], a[:, 1] = -x[:, 1], x[:, 0]
        vecs.append(compat.petsc_vec(f).copy())
    _orthonormalize(vecs)
    return PETSc.NullSpace().create(vectors=vecs, comm=V.mesh.comm)


def _orthonormalize(vecs):
    for i, v in enumerate(vecs):
        for w in vecs[:i]:
            v.axpy(-v.dot(w), w)
        v.normalize()


def reason_name(reason: int) -> str:
    """Name of a SNES converged reason (e.g. 'CONVERGED_FNORM_RELATIVE', 'DIVERGED_FNORM_NAN')."""
    names = {v: k for k, v in vars(PETSc.SNES.ConvergedReason).items()
             if isinstance(v, int) and not k.startswith("_")}
    return names.get(reason, str(reason))


def ksp_reason_name(reason: int) -> str:
    """The name of a PETSc KSP converged reason (its number as text when unknown)."""
    names = {v: k for k, v in vars(PETSc.KSP.ConvergedReason).items()
             if isinstance(v, int) and not k.startswith("_")}
    return names.get(reason, str(reason))


def check_constrained(V: dolfinx.fem.FunctionSpace, bcs: Sequence[compat.DirichletBC],
                      modes: PETSc.NullSpace | None = None) -> None:
    """Refuse Dirichlet conditions `bcs` on V that leave a rigid-body motion free (the
    stiffness matrix would be singular at every step): the rigid `modes` (default
    `rigid_body_modes(V)`) restricted to the Dirichlet dofs must be linearly independent.
    Raises `ParameterError` naming what is free."""
    vecs = (rigid_body_modes(V) if modes is None else modes).getVecs()
    on_bc, b = [], vecs[0].duplicate()
    for m in vecs:
        a = m.duplicate()
        a.zeroEntries()
        b.zeroEntries()
        compat.set_bc(a, bcs, m, -1.0)     # m − g on the Dirichlet dofs
        compat.set_bc(b, bcs)              # g there
        a.axpy(1.0, b)                     # m on the Dirichlet dofs, 0 elsewhere
        on_bc.append(a)
    gram = [[u.dot(v) for v in on_bc] for u in on_bc]
    for v in (*on_bc, b):                  # dropped Vecs are not freed on this stack
        v.destroy()
    eig, vec = np.linalg.eigh(np.array(gram))
    if eig[0] <= 1e-10 * max(eig[-1], 1e-300):
        names = ("translation in x", "translation in y", "rotation")
        free = ", ".join(f"{w:+.2f} {n}" for w, n in zip(vec[:, 0], names) if abs(w) > 1e-3)
        raise ParameterError(f"bcs = {len(bcs)} Dirichlet condition(s) is not allowed: they "
                             f"leave a rigid-body motion free ({free}; orthonormalised modes), "
                             "so the stiffness is singular; expected conditions that fix both "
                             "translations and the rotation")
