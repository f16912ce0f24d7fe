"""The loading of a problem as data, so that a step's initial guess follows the loading and
not the time step.

dt is the material's time (it sets the plastic rates ε̇s = Δεs/dt); the load increment is the
change of the boundary data.  A predictor that scales the last increment by dt/dt_last assumes
the two are proportional: a user's loop that changes its displacement increment at fixed dt,
or a relaxation step (data fixed, dt > 0), is then mispredicted (platform notes).

`BoundaryData` holds the data as two vectors — g, the Dirichlet values on their dofs (0
elsewhere), and f, the external force vector (tractions and body force) — at the last two
commits.  `ratio()` compares the new increment with the last one::

    Δd = s·Δd_last  →  s          (extrapolate: u0 = u_n + s·Δu_last)
    Δd = 0          →  0          (a hold: u0 = u_n on its first step; on the next ones the
                                   problem extrapolates the hold's own motion over dt — creep
                                   under a held load keeps moving, relaxation barely does)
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
    """g and f of `bcs` and the linear form `external` (None: no loads) at the last commits.

    It owns its eight vectors and reuses them step after step: petsc4py on this stack does not
    free the memory of a Vec that Python drops without `destroy()` (measured: 13 kB per
    dropped Vec of 2 000 dofs, for ever), so a new Vec per step would grow a long run by
    gigabytes."""

    def __init__(self, bcs: Sequence[compat.DirichletBC], external: ufl.Form | None,
                 template: PETSc.Vec, displacement: PETSc.Vec | None = None) -> None:
        """`displacement`: the committed one (default: 0); its values on the Dirichlet dofs are
        the committed g, whatever values the conditions hold already: a first step that also
        carries u to data set before the problem was made (a platen's initial offset) must not
        make the next step's extrapolation repeat that move."""
        self.bcs = bcs
        self.form = None if external is None else dolfinx.fem.form(external)
        self._now, self._diff, self.committed = _pair(template), _pair(template), _pair(template)
        self._increment = _pair(template)
        self.has_increment = False     # Δd of the last committed step known (not before the first)
        g, f = self.now()
        f.copy(self.committed[1])
        mismatch = self._diff[0]       # g − u on the Dirichlet dofs, 0 elsewhere
        with mismatch.localForm() as local:
            local.set(0.0)
        compat.set_bc(mismatch, bcs, displacement)
        self.committed[0].waxpy(-1.0, mismatch, g)

    def now(self) -> tuple[PETSc.Vec, PETSc.Vec]:
        """(g, f) at the present values of the Dirichlet data and loads (the object's own
        vectors: valid until the next `now()`)."""
        g, f = self._now
        for v in (g, f):      # ghosts too: assembly adds into them, and they go to their owners
            with v.localForm() as local:
                local.set(0.0)
        compat.set_bc(g, self.bcs)
        if self.form is not None:
            dolfinx.fem.petsc.assemble_vector(f, self.form)
            f.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return g, f

    def ratio(self, data: Sequence[PETSc.Vec] | None = None) -> float | None:
        """s with now − committed = s·(last increment), 0.0 if nothing changed, None if the
        change is not proportional to the last one (or there is none)."""
        new = self._diff
        for src, d, c in zip(data or self.now(), new, self.committed):
            d.waxpy(-1.0, c, src)                      # d = src − c
        sizes = [d.norm() for d in new]
        if max(sizes) == 0.0:
            return 0.0
        if not self.has_increment:
            return None
        s = []
        for d, last, size in zip(new, self._increment, sizes):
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

    @property
    def holding(self) -> bool:
        """True when the last committed step left the data unchanged (a hold)."""
        return self.has_increment and max(v.norm() for v in self._increment) == 0.0

    def commit(self, data: Sequence[PETSc.Vec] | None = None) -> None:
        """The data `data` (default: now) becomes the committed one; its change the increment."""
        for src, inc, c in zip(data or self.now(), self._increment, self.committed):
            inc.waxpy(-1.0, c, src)
            src.copy(c)
        self.has_increment = True

    # -- checkpoints: the four vectors as local arrays ----------------------------------------
    def arrays(self) -> dict[str, np.ndarray]:
        """The committed data and their last increments as local arrays (for a checkpoint)."""
        g, f = (v.array_r.copy() for v in self.committed)
        dg, df = (v.array_r.copy() if self.has_increment else np.zeros_like(v.array_r)
                  for v in self._increment)
        return {"g": g, "f": f, "g_increment": dg, "f_increment": df}

    def load_arrays(self, arrays: Mapping[str, npt.ArrayLike], has_increment: bool) -> None:
        """Restore what `arrays` returned."""
        names = ("g", "f", "g_increment", "f_increment")
        for name, v in zip(names, (*self.committed, *self._increment)):
            v.array[:] = arrays[name]
        self.has_increment = bool(has_increment)


def _pair(template):
    """Two zero vectors of the layout of `template`."""
    out = []
    for _ in range(2):
        v = template.duplicate()
        with v.localForm() as local:
            local.set(0.0)
        out.append(v)
    return out
