"""Indirect displacement control: follow an equilibrium path through a snap-back.

Under plain displacement control the load parameter λ — the value of one Dirichlet Constant,
e.g. the top-platen displacement — is prescribed.  Where a shear band softens faster than
the rest of the sample can unload elastically, the global response turns back (snap-back):
past that point no equilibrium state exists for a slightly larger λ, and Newton with any
step size fails.  Servo-controlled laboratory tests follow such a path by controlling a
quantity that keeps growing instead (e.g. the lateral expansion); this is the same idea.

λ becomes an unknown and one linear constraint  l·u = c  fixes it.  Each Newton iteration is
a bordered solve with the Jacobian K (identity on Dirichlet rows) of the displacement problem:

    K a = −r(u; λ)            the displacement correction at fixed λ
    K b = −∂r/∂λ              the response to a unit change of λ (a lifting of a unit BC)
    δλ  = (c − l·(u + a)) / (l·b),   u ← u + a + δλ b,   λ ← λ + δλ

which is Newton's method on the augmented system [r; l·u − c] (quadratic convergence is
kept; the constraint holds exactly after the first iteration since it is linear).  Both solves
reuse one factorisation.  Convergence: the same residual test as the SNES solves.
"""
from __future__ import annotations

import numpy as np
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.fem.petsc

from . import compat

CONVERGED, DIVERGED_MAX_IT, DIVERGED_NAN = (PETSc.SNES.ConvergedReason.CONVERGED_FNORM_ABS,
                                            PETSc.SNES.ConvergedReason.DIVERGED_MAX_IT,
                                            PETSc.SNES.ConvergedReason.DIVERGED_FNORM_NAN)


class IndirectControl:
    """λ = `constant.value` (the Dirichlet value of some of `problem.bcs`) solved together with
    u under the constraint l·u = `target`, where l is the vector of the linear form
    `functional` (a UFL form linear in the test function of V, e.g. a mean boundary
    displacement).  Set `target` before each `PlasticityProblem.solve(dt, control=self)`.

    `predict(dt)` moves λ along its last committed increment (scaled by dt over the problem's
    last committed step, like its displacement predictor) as the starting guess; call
    `commit()` after the problem's commit, `reject()` with its reject (also for steps solved
    without this control, so λ's increment is known when it takes over)."""

    def __init__(self, problem, constant, functional):
        self.problem, self.constant = problem, constant
        self.l = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(functional))
        self.l.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self.target = None
        self.max_it = int(problem.options.get("snes_max_it", 25))
        self._lam_committed = float(constant.value)
        self._dlam_last = 0.0

    def value(self, x=None):
        """l·u at the displacement vector x (default: the problem's current u)."""
        return float(self.l.dot(x if x is not None else compat.petsc_vec(self.problem.u)))

    # -- step bookkeeping -------------------------------------------------------------------
    @property
    def dt_last(self):
        """Length of the problem's last committed step."""
        return self.problem._dt_last

    def predict(self, dt):
        self.constant.value = self._lam_committed + (dt / self.dt_last) * self._dlam_last

    def commit(self):
        lam = float(self.constant.value)
        self._dlam_last, self._lam_committed = lam - self._lam_committed, lam

    def reject(self):
        self.constant.value = self._lam_committed

    def as_dict(self):
        return {"lambda": self._lam_committed, "dlambda": self._dlam_last}

    def load(self, d):
        self._lam_committed, self._dlam_last = float(d["lambda"]), float(d["dlambda"])
        self.constant.value = self._lam_committed

    # -- the bordered Newton loop ------------------------------------------------------------
    def iterate(self, x, tol):
        """Newton on [r(u, λ); l·u − target] from x (updated in place) → (reason, iterations)."""
        pb = self.problem
        b, a, w, db = pb._b, x.duplicate(), x.duplicate(), x.duplicate()
        ksp = pb.snes.getKSP()
        try:
            for it in range(self.max_it + 1):
                pb._snes_function(None, x, b)
                norm = b.norm()
                pb._norms.append(float(norm))
                if not np.isfinite(norm):
                    return DIVERGED_NAN, it
                if norm <= tol and it > 0:
                    return CONVERGED, it
                if it == self.max_it:
                    return DIVERGED_MAX_IT, it
                pb._snes_jacobian(None, x, pb._A, pb._A)
                ksp.setOperators(pb._A)
                ksp.solve(b, a)
                a.scale(-1.0)
                self._unit_lifting(w)
                ksp.solve(w, db)
                dlam = (self.target - self.l.dot(x) - self.l.dot(a)) / self.l.dot(db)
                x.axpy(1.0, a)
                x.axpy(dlam, db)
                self.constant.value = float(self.constant.value) + dlam
        finally:
            for v in (a, w, db):
                v.destroy()

    def _unit_lifting(self, w):
        """w = −∂r/∂λ: −K_ib e in the free rows and e on the Dirichlet rows, where e is 1 on the
        dofs of `constant`'s conditions (the other Dirichlet values are 0 here: platens and
        pins; a non-zero one would need its own unit field)."""
        pb, lam = self.problem, float(self.constant.value)
        self.constant.value = 1.0
        with w.localForm() as loc:
            loc.set(0.0)
        compat.apply_lifting(w, [pb.J_form], [pb.bcs], [], 1.0)
        w.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(w, pb.bcs, None, 1.0)
        self.constant.value = lam
