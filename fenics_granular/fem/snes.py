"""PETSc SNES wiring: default options, pass-through of user options, rigid-body near-nullspace.

Defaults: Newton with a full step (``newtonls`` + ``basic`` line search), direct LU by MUMPS,
``snes_rtol`` 1e-10.  Options are merged, later wins: `DEFAULTS` < unprefixed ``snes_/ksp_/pc_/
mat_/mg_/npc_`` entries (and ``redundant_/telescope_/sub_``: the inner solvers of those PCs and
of block Jacobi/ASM) already in the global PETSc options database (e.g. from
``petsc4py.init(sys.argv)`` or `options_from_argv`) < the `petsc_options` dict (scene file).
They are written under the problem's own prefix and stay there: PETSc reads some only at
set-up (MUMPS's ``mat_mumps_`` ones at the first factorisation, an inner PC's at its first
solve); the prefix is the problem's own, so two problems never see each other's options.  A name PETSc did not read there but that is
close to one it did (``snes_linesarch_type``) is reported by an `OptionWarning` naming both:
petsc4py 3.18 cannot ask which options were used, so ``setFromOptions`` runs with PETSc's
``-help`` on and the names it prints are the ones read (`_read_names`).  Only ``snes_``/``ksp_``/
``pc_``/``npc_`` names are checked (``npc_``: a nonlinear preconditioner's, e.g. ``snes_type
ngmres`` over ``npc_snes_type newtonls``, whose KSP needs its own ``npc_ksp_``/``npc_pc_``
options) — ``mat_`` and ``mg_`` ones are read later, at the factorisation or the multigrid
set-up — and only near misses, so an option the chosen types simply ignore (``ksp_rtol``
with ``preonly``) or one read at solve time (``snes_view``) is not reported.

GMRES + GAMG: ``{"ksp_type": "gmres", "pc_type": "gamg", "ksp_rtol": 1e-12}``.  The rigid-body
modes are always attached as near-nullspace; with GAMG the default Chebyshev smoother met an
indefinite preconditioner on plastic tangents (platform notes), so its eigenvalue estimate is
widened (`GAMG_DEFAULTS`) unless the user sets it.
"""
from __future__ import annotations

import contextlib
import ctypes
import itertools
import os
import re
import sys
import tempfile
import warnings
from typing import TYPE_CHECKING

import numpy as np

from petsc4py import PETSc

from ..errors import OptionWarning, ParameterError, closest
from . import compat

if TYPE_CHECKING:
    from .problem import PlasticityProblem
    from collections.abc import Iterable, Mapping

    from mpi4py import MPI

    import dolfinx.fem

DEFAULTS = {
    "snes_type": "newtonls",
    "snes_linesearch_type": "basic",
    "snes_rtol": 1e-10,
    "snes_atol": 1e-10,   # N/m; nodal forces are ~1e2 N/m at 100 kPa and h = 1 mm
    "snes_stol": 0.0,     # never stop on a small step: the residual decides
    "snes_max_it": 25,
    "ksp_type": "preonly",
    "pc_type": "lu",
    "pc_factor_mat_solver_type": "mumps",
}
GAMG_DEFAULTS = {"mg_levels_ksp_chebyshev_esteig": "0,0.2,0,1.3"}
PASS_THROUGH = ("snes_", "ksp_", "pc_", "mat_", "mg_", "npc_", "redundant_", "telescope_", "sub_")
CHECKED = ("snes_", "ksp_", "pc_", "npc_")  # read in setFromOptions (mat_, mg_: later)
_counter = itertools.count()


def options_from_argv(argv: Iterable[str]) -> dict[str, str]:
    """``["-snes_type", "newtonls", "-snes_monitor", ...]`` → dict (a flag maps to "")."""
    out, key = {}, None
    for tok in argv:
        if tok.startswith("-") and not _is_number(tok):
            key = tok.lstrip("-")
            out[key] = ""
        elif key is not None:
            out[key] = tok
            key = None
    return out


def _is_number(tok):
    try:
        float(tok)
        return True
    except ValueError:
        return False


def merged_options(petsc_options: Mapping[str, str | float | bool] | None = None) -> dict[str, str | float | bool]:
    """DEFAULTS < global unprefixed pass-through options < `petsc_options`."""
    opts = dict(DEFAULTS)
    glob = PETSc.Options().getAll()
    opts.update({k: v for k, v in glob.items() if k.startswith(PASS_THROUGH)})
    opts.update({k.lstrip("-"): v for k, v in (petsc_options or {}).items()})
    if opts.get("pc_type") == "gamg":
        for k, v in GAMG_DEFAULTS.items():
            opts.setdefault(k, v)
    return opts


def create_snes(comm: MPI.Comm, options: Mapping[str, str | float | bool], prefix: str | None = None) -> PETSc.SNES:
    """A SNES with its own options prefix, configured from `options` (dict)."""
    snes = PETSc.SNES().create(comm)
    _configure(snes, options, prefix, lambda: snes.getKSP().setFromOptions())
    snes.setErrorIfNotConverged(False)
    return snes


def create_ksp(comm: MPI.Comm, options: Mapping[str, str | float | bool], prefix: str | None = None) -> PETSc.KSP:
    """A KSP configured from the ``ksp_``, ``pc_``, ``mat_`` and ``mg_`` entries of `options`
    (e.g. for a linear reference solve with the same solver as the Newton iterations)."""
    ksp = PETSc.KSP().create(comm)
    _configure(ksp, {k: v for k, v in options.items() if not k.startswith("snes_")}, prefix)
    return ksp


def _configure(obj, options, prefix, after=None):
    prefix = prefix or f"fg{next(_counter)}_"
    obj.setOptionsPrefix(prefix)
    db = PETSc.Options()
    for k, v in options.items():
        db[prefix + k] = _petsc_value(v)
    try:
        read = _read_names(obj, prefix, after)
    except PETSc.Error as e:          # e.g. an unknown type: named here, not as a PETSc traceback
        raise ParameterError(f"petsc_options = {dict(options)!r} is not allowed: PETSc refused them in "
                             f"setFromOptions (error code {e.ierr}); expected option names and values PETSc "
                             "knows, e.g. snes_linesearch_type = bt") from None
    except BaseException:
        for k in options:
            db.delValue(prefix + k)
        raise
    _warn_misspelled(options, read)


def _read_names(obj, prefix, after=None):
    """Run obj.setFromOptions() (and `after`) with PETSc's -help on; the option names (without
    `prefix`) PETSc read, from the help text rank 0 prints — captured at the file descriptor
    and at sys.stdout, so nothing reaches the terminal — and broadcast to the other ranks
    (None, and no check, where there is no stdout to capture or the user asked for -help)."""
    def configure():
        obj.setFromOptions()
        if after is not None:
            after()

    db = PETSc.Options()
    if db.hasName("help"):                  # the user asked for PETSc's help: it is theirs to read
        configure()
        return None
    db["help"] = ""
    try:
        text = _captured(configure)
    finally:
        db.delValue("help")
    comm = obj.getComm().tompi4py()
    names = None
    if comm.rank == 0 and text is not None:
        names = set(re.findall("-" + re.escape(prefix) + r"([A-Za-z0-9_]+)", text))
    return comm.bcast(names, root=0)


def _captured(call):
    """call() with stdout going to a temporary file; its text, or None when fd 1 cannot be
    redirected (then it runs as it is)."""
    _flush()
    try:
        saved = os.dup(1)
    except OSError:
        call()
        return None
    try:
        with tempfile.TemporaryFile(mode="w+") as f:
            os.dup2(f.fileno(), 1)
            try:            # petsc4py may print through Python's sys.stdout instead of C's
                with contextlib.redirect_stdout(f):
                    call()
            finally:
                _flush()            # PETSc prints through C stdio: its buffer must reach the file
                os.dup2(saved, 1)
            f.seek(0)
            return f.read()
    finally:
        os.close(saved)


def _flush():
    """Flush Python's and C's stdout buffers."""
    if sys.stdout is not None:
        sys.stdout.flush()
    ctypes.CDLL(None).fflush(None)


def _warn_misspelled(options, read):
    """`OptionWarning` for each checked option not read whose name is close to one that was."""
    if read is None:
        return
    for k in options:
        if k.startswith(CHECKED) and k not in read:
            near = closest(k, read, cutoff=0.85)
            if near:
                warnings.warn(f"PETSc option {k!r} was not read: did you mean {near!r}? (it is "
                              "ignored as written)", OptionWarning, stacklevel=5)


def _petsc_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return v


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


def check_constrained(problem: PlasticityProblem, modes: PETSc.NullSpace) -> None:
    """Refuse Dirichlet conditions that leave a rigid-body motion free (the stiffness matrix
    would be singular at every step): the rigid `modes` restricted to the Dirichlet dofs must be
    linearly independent.  Raises `ParameterError` naming what is free."""
    vecs = modes.getVecs()
    on_bc, b = [], vecs[0].duplicate()
    for m in vecs:
        a = m.duplicate()
        a.zeroEntries()
        b.zeroEntries()
        compat.set_bc(a, problem.bcs, m, -1.0)     # m − g on the Dirichlet dofs
        compat.set_bc(b, problem.bcs)              # g there
        a.axpy(1.0, b)                             # m on the Dirichlet dofs, 0 elsewhere
        on_bc.append(a)
    gram = [[u.dot(v) for v in on_bc] for u in on_bc]
    for v in (*on_bc, b):                          # dropped Vecs are not freed on this stack
        v.destroy()
    eig, vec = np.linalg.eigh(np.array(gram))
    if eig[0] <= 1e-10 * max(eig[-1], 1e-300):
        names = ("translation in x", "translation in y", "rotation")
        free = ", ".join(f"{w:+.2f} {n}" for w, n in zip(vec[:, 0], names) if abs(w) > 1e-3)
        raise ParameterError(f"bcs = {len(problem.bcs)} Dirichlet condition(s) is not allowed: they leave a "
                             f"rigid-body motion free ({free}; orthonormalised modes), so the stiffness is "
                             "singular; expected conditions that fix both translations and the rotation")
