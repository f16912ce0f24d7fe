"""Which BLAS/LAPACK this process runs on (Linux: from /proc/self/maps).

MUMPS does its dense frontal-matrix work in BLAS/LAPACK; Debian's dolfinx packages leave the
*reference* implementation (`libblas3`, `liblapack3`) as the system alternative unless an
optimised one is installed, and the reference one makes a MUMPS factorisation ≈ 2.5× slower
(platform notes).  Call after the libraries are loaded (import petsc4py/dolfinx first)."""
from __future__ import annotations

import os
import re

_LIB = re.compile(r"(\S*/(lib(?:open)?blas[^/\s]*|liblapack[^/\s]*|libmkl[^/\s]*|libblis[^/\s]*))$")
# where Debian's reference netlib libraries live (alternatives point here when nothing better is
# installed)
_REFERENCE_DIRS = ("/blas/", "/lapack/")


def loaded_blas(maps: str = "/proc/self/maps") -> tuple[list[str], bool]:
    """(resolved paths of the BLAS/LAPACK libraries mapped into this process, True when one of
    them is the reference netlib BLAS or LAPACK).  ([], False) where /proc is not available."""
    try:
        with open(maps) as f:
            lines = f.read().splitlines()
    except OSError:
        return [], False
    found = set()
    for line in lines:
        m = _LIB.search(line)
        if m:
            found.add(os.path.realpath(m.group(1)))
    libs = sorted(found)
    return libs, any(d in p for p in libs for d in _REFERENCE_DIRS)
