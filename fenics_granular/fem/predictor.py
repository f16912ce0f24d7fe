"""The loading of a problem as data, so that a step's initial guess follows the loading and
not the time step.

dt is the material's time (it sets the plastic rates ε̇s = Δεs/dt); the load increment is the
change of the boundary data.  A predictor that scales the last increment by dt/dt_last assumes
the two are proportional: a user's loop that changes its displacement increment at fixed dt,
or a relaxation step (data fixed, dt > 0), is then mispredicted (platform notes).

`BoundaryData` holds the data as two vectors — g, the Dirichlet values on their dofs (0
elsewhere), and f, the external force vector (tractions and body force) — at the last two
commits.  `ratio()` compares the new increment with the last one:

    Δd = s·Δd_last  →  s          (extrapolate: u0 = u_n + s·Δu_last)
    Δd = 0          →  0          (relaxation: u0 = u_n)
    otherwise       →  None       (no extrapolation fits: one tangent solve instead)

Each of g and f is compared on its own (they have different units); both must give the same s.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from petsc4py import PETSc

import dolfinx.fem.petsc

from . import compat

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    import numpy.typing as npt
    import ufl

PROPORTIONAL = 1e-6        # relative misfit below which Δd counts as parallel to Δd_last


class BoundaryData:
    """g and f of `bcs` and the linear form `external` (None: no loads) at the last commits."""

    def __init__(self, bcs: Sequence[compat.DirichletBC], external: ufl.Form | None, template: PETSc.Vec) -> None:
        self.bcs, self.template = bcs, template
        self.form = None if external is None else dolfinx.fem.form(external)
        self.committed = self.now()
        self.increment = None          # Δd of the last committed step (None before the first)

    def now(self) -> tuple[PETSc.Vec, PETSc.Vec]:
        """(g, f) at the present values of the Dirichlet data and loads (new vectors)."""
        g, f = _zeros(self.template), _zeros(self.template)
        compat.set_bc(g, self.bcs)
        if self.form is not None:
            dolfinx.fem.petsc.assemble_vector(f, self.form)
            f.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return g, f

    def ratio(self, data: Sequence[PETSc.Vec] | None = None) -> float | None:
        """s with now − committed = s·(last increment), 0.0 if nothing changed, None if the
        change is not proportional to the last one (or there is none)."""
        new = [d.copy() for d in (data or self.now())]
        for d, c in zip(new, self.committed):
            d.axpy(-1.0, c)
        sizes = [d.norm() for d in new]
        if max(sizes) == 0.0:
            return 0.0
        if self.increment is None:
            return None
        s = []
        for d, last, size in zip(new, self.increment, sizes):
            scale = last.norm()
            if scale == 0.0:
                if size > 0.0:
                    return None                    # a kind of loading that did not change before
                continue
            k = d.dot(last) / scale ** 2
            d.axpy(-k, last)
            if d.norm() > PROPORTIONAL * max(size, abs(k) * scale):
                return None
            s.append(k)
        if max(s) - min(s) > PROPORTIONAL * max(1.0, max(abs(v) for v in s)):
            return None
        return float(np.mean(s))

    def commit(self, data: Sequence[PETSc.Vec] | None = None) -> None:
        """The data `data` (default: now) becomes the committed one; its change the increment."""
        data = data or self.now()
        self.increment = [d.copy() for d in data]
        for d, c in zip(self.increment, self.committed):
            d.axpy(-1.0, c)
        self.committed = [d.copy() for d in data]

    # -- checkpoints: the four vectors as local arrays ----------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        inc = self.increment or [_zeros(self.template), _zeros(self.template)]
        return {"g": self.committed[0].array_r.copy(), "f": self.committed[1].array_r.copy(),
                "g_increment": inc[0].array_r.copy(), "f_increment": inc[1].array_r.copy()}

    def load(self, arrays: Mapping[str, npt.ArrayLike], has_increment: bool) -> None:
        vecs = []
        for name in ("g", "f", "g_increment", "f_increment"):
            v = self.template.duplicate()
            v.array[:] = arrays[name]
            vecs.append(v)
        self.committed = vecs[:2]
        self.increment = vecs[2:] if has_increment else None


def _zeros(template):
    v = template.duplicate()
    v.zeroEntries()
    return v
