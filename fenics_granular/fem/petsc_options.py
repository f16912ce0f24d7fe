"""PETSc options of a problem's solvers: defaults, merging, command-line parsing, the options
database under a prefix, and the opt-in spell check of option names.

Options are merged, later wins: `DEFAULTS` < unprefixed ``snes_/ksp_/pc_/mat_/mg_/npc_``
entries (and ``redundant_/telescope_/sub_/fieldsplit_``: the inner solvers of those PCs, of
block Jacobi/ASM and of a field split) already in the global PETSc options database (e.g. from
``petsc4py.init(sys.argv)`` or `options_from_argv`) < the `petsc_options` dict (scene file).
A problem's `linear_solver` (`fem.block_solvers`) puts its options between `DEFAULTS` and the
global ones.  `configure` writes them under
the solver's own prefix and runs ``setFromOptions``; the options PETSc reads only at set-up
(`READ_AT_SET_UP`: MUMPS's ``mat_mumps_`` ones at the first factorisation, GAMG's levels, an
inner PC's) stay until the problem's first solve (`release`), the others go at once.  The prefix
is the solver's own, so two problems never see each other's options.

The spell check (``check_spelling=True``; the scenes' CLI and the bench ask for it): a name
PETSc did not read but that is close to one it did (``snes_linesarch_type``) is reported by an
`OptionWarning` naming both.  petsc4py 3.18 cannot ask which options were used, so
``setFromOptions`` runs with PETSc's ``-help`` on and the names it prints are the ones read
(`read_names`, the output captured at the file descriptor through ctypes).  Only ``snes_``/
``ksp_``/``pc_``/``npc_`` names are checked (``npc_``: a nonlinear preconditioner's, e.g.
``snes_type ngmres`` over ``npc_snes_type newtonls``, whose KSP needs its own ``npc_ksp_``/
``npc_pc_`` options) — ``mat_`` and ``mg_`` ones are read later, at the factorisation or the
multigrid set-up — and only near misses, so an option the chosen types simply ignore
(``ksp_rtol`` with ``preonly``) or one read at solve time (``snes_view``) is not reported.
"""
from __future__ import annotations

import atexit
import contextlib
import ctypes
import itertools
import os
import re
import sys
import tempfile
import warnings
from typing import TYPE_CHECKING

from petsc4py import PETSc

from ..errors import OptionWarning, ParameterError, closest

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Mapping

    Options = Mapping[str, str | float | bool]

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
PASS_THROUGH = ("snes_", "ksp_", "pc_", "mat_", "mg_", "npc_", "redundant_", "telescope_", "sub_",
                "fieldsplit_")
CHECKED = ("snes_", "ksp_", "pc_", "npc_")  # read in setFromOptions (mat_, mg_: later)
# read only when the solver is set up (the factorisation, GAMG's levels, an inner PC's solver)
READ_AT_SET_UP = ("mat_", "mg_", "redundant_", "telescope_", "sub_", "fieldsplit_")
_counter = itertools.count()
_written: set[str] = set()      # the option names `configure` left in the database


def release(prefix: str, options: Iterable[str]) -> None:
    """Take a solver's `options` (names under `prefix`) out of the database once it is set up
    (its first solve has read them all): the database holds at most 512 entries (PETSc 3.18),
    which a session of many problems would fill."""
    db = PETSc.Options()
    for k in options:
        db.delValue(prefix + k)
        _written.discard(prefix + k)


@atexit.register                # before PETSc's own finalisation (registered earlier: LIFO)
def _forget_written() -> None:
    """Take the options still there out at exit: PETSc 3.22 lists every option left unused at
    finalisation (a default for another solver type, e.g. GAMG's mg_levels_)."""
    db = PETSc.Options()
    for name in _written:
        db.delValue(name)
    _written.clear()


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


def merged_options(petsc_options: Options | None = None,
                   base: Options | None = None) -> dict[str, str | float | bool]:
    """DEFAULTS < `base` (e.g. a `fem.block_solvers.solver_options`) < global unprefixed
    pass-through options < `petsc_options`."""
    opts = {**DEFAULTS, **(base or {})}
    glob = PETSc.Options().getAll()
    opts.update({k: v for k, v in glob.items() if k.startswith(PASS_THROUGH)})
    opts.update({k.lstrip("-"): v for k, v in (petsc_options or {}).items()})
    if opts.get("pc_type") == "gamg":
        for k, v in GAMG_DEFAULTS.items():
            opts.setdefault(k, v)
    return opts


def petsc_value(v: str | float | bool) -> str | float:
    """An option value as the options database takes it (booleans as "true"/"false")."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return v


def configure(obj: PETSc.Object, options: Options, prefix: str | None = None,
              after: Callable[[], None] | None = None, check_spelling: bool = False) -> None:
    """`obj.setFromOptions()` (then `after()`) with `options` under `prefix` (a fresh one if
    None) in the options database; those PETSc reads only at set-up (`READ_AT_SET_UP`) stay
    there until `release`, the others (and all, if PETSc refuses them) are removed again; with
    `check_spelling`, an `OptionWarning` for each near miss of a name PETSc read (module
    docstring)."""
    prefix = prefix or f"fg{next(_counter)}_"
    obj.setOptionsPrefix(prefix)
    db = PETSc.Options()
    for k, v in options.items():
        db[prefix + k] = petsc_value(v)
    try:
        read = _set_from_options(obj, prefix, after, check_spelling)
    except BaseException as e:
        release(prefix, options)
        if not isinstance(e, PETSc.Error):
            raise
        # e.g. an unknown type: named here, not as a PETSc traceback
        raise ParameterError(f"petsc_options = {dict(options)!r} is not allowed: PETSc refused "
                             f"them in setFromOptions (error code {e.ierr}); expected option "
                             "names and values PETSc knows, e.g. snes_linesearch_type = bt"
                             ) from None
    # what setFromOptions read can go; what PETSc reads at set-up stays until `release`
    release(prefix, [k for k in options if not k.startswith(READ_AT_SET_UP)])
    _written.update(prefix + k for k in options if k.startswith(READ_AT_SET_UP))
    _warn_misspelled(options, read)


def _set_from_options(obj, prefix, after, check_spelling):
    """Run obj.setFromOptions() and `after`; the names read (`read_names`) when checked."""
    def run():
        obj.setFromOptions()
        if after is not None:
            after()

    if check_spelling:
        return read_names(obj, prefix, run)
    run()
    return None


def read_names(obj: PETSc.Object, prefix: str, run: Callable[[], None]) -> set[str] | None:
    """run() with PETSc's -help on; the option names (without `prefix`) PETSc read, from the
    help text rank 0 prints — captured at the file descriptor and at sys.stdout, so nothing
    reaches the terminal — and broadcast to the other ranks (None, and no check, where there is
    no stdout to capture or the user asked for -help)."""
    db = PETSc.Options()
    if db.hasName("help"):                  # the user asked for PETSc's help: it is theirs to read
        run()
        return None
    db["help"] = ""
    try:
        text = _captured(run)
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
    """`OptionWarning` for each checked option not read whose name is close to one that was
    (stacklevel: the caller of `PlasticityProblem`, through configure and create_snes)."""
    if read is None:
        return
    for k in options:
        if k.startswith(CHECKED) and k not in read:
            near = closest(k, read, cutoff=0.85)
            if near:
                warnings.warn(f"PETSc option {k!r} was not read: did you mean {near!r}? (it is "
                              "ignored as written)", OptionWarning, stacklevel=5)
