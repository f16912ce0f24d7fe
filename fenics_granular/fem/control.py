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
reuse one factorisation.  Convergence: the same residual test as the SNES solves, and SNES's
divergence test (‖r‖ > snes_divergence_tolerance · ‖r0‖, 1e4 unless the options say otherwise;
−1 switches it off), as SNES stops an axial step: a diverging bordered iteration runs λ off
geometrically (seen at the 0.5 mm snap-back: ‖r‖ 1e2 → 6e38 and λ → 1e28 in 25 iterations, all
of them wasted factorisations).  Only the problem's public surface is used: the
`ControlledProblem` protocol below, which `fem.problem.PlasticityProblem` satisfies.  With a
nonlocal law the unknowns are [u, ε̄] and so are a, b: l and ∂r/∂λ live in u's rows (and the
field rows' coupling to u's Dirichlet dofs), the bordered step is otherwise the same.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.fem.petsc

from ..errors import require, require_finite
from . import compat

if TYPE_CHECKING:
    from collections.abc import Mapping

    import ufl

_REASON = PETSc.SNES.ConvergedReason
CONVERGED, DIVERGED_MAX_IT = _REASON.CONVERGED_FNORM_ABS, _REASON.DIVERGED_MAX_IT
DIVERGED_NAN, DIVERGED_DTOL = _REASON.DIVERGED_FNORM_NAN, _REASON.DIVERGED_DTOL
DIVERGENCE_TOLERANCE = 1e4      # PETSc's default snes_divergence_tolerance


class ControlledProblem(Protocol):
    """What the control needs of a problem (`fem.problem.PlasticityProblem` has it all)."""

    u: dolfinx.fem.Function                 # the displacement
    bcs: list                               # its Dirichlet conditions
    options: dict                           # PETSc options (snes_max_it, ..._divergence_tolerance)
    tolerance: float                        # the step's residual tolerance

    @property
    def committed_displacement(self) -> np.ndarray:
        """The displacement dof values of the committed step [m]."""

    @property
    def linear_solver(self) -> PETSc.KSP:
        """The KSP whose operator is the Jacobian last assembled."""

    def residual(self, x: PETSc.Vec) -> PETSc.Vec:
        """The residual at the unknowns `x` (Dirichlet rows x − g)."""

    def jacobian(self, x: PETSc.Vec) -> PETSc.Mat:
        """The Jacobian at `x` (Dirichlet rows and columns identity)."""

    def lift_dirichlet(self, out: PETSc.Vec) -> PETSc.Vec:
        """`out` ← the response to the present Dirichlet values with u = 0 (−K_fd g; g)."""

    def displacement_rows(self, v: PETSc.Vec) -> PETSc.Vec:
        """A vector of the unknowns with the displacement vector `v` in u's rows."""


class IndirectControl:
    """λ = `constant.value` (the Dirichlet value of some of `problem.bcs`) solved together with
    u under the constraint l·u = `target`, where l is the vector of the linear form
    `functional` (a UFL form linear in the test function of V, e.g. a mean boundary
    displacement).  Set `target`, then `problem.solve(dt, control=self)`.

    The predictor follows the control's data: λ and u move along their last committed
    increments scaled by (target − c_n)/(c_n − c_{n−1}), c = l·u at the commits.  Call
    `commit()` after the problem's commit, `reject()` with its reject — also for steps solved
    without this control, so the increments are known when it takes over."""

    def __init__(self, problem: ControlledProblem, constant: dolfinx.fem.Constant,
                 functional: ufl.Form) -> None:
        self.problem, self.constant = problem, constant
        require("IndirectControl constant", f"Constant({float(constant.value):g})",
                _moves_dirichlet_values(problem, constant),
                "the Constant of one of the problem's Dirichlet conditions (λ is a prescribed "
                "displacement)")
        self.l_u = dolfinx.fem.petsc.assemble_vector(dolfinx.fem.form(functional))
        self.l_u.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._l_x = problem.displacement_rows(self.l_u)       # l on the unknowns' vector
        self.target = None
        self.max_it = int(problem.options.get("snes_max_it", 25))
        self.divtol = float(problem.options.get("snes_divergence_tolerance", DIVERGENCE_TOLERANCE))
        self._lam_committed, self._dlam_last = float(constant.value), 0.0
        self._c_committed, self._dc_last = self.value(problem.committed_displacement), 0.0

    def value(self, u: np.ndarray | PETSc.Vec | None = None) -> float:
        """l·u for dof values `u` (an array or a Vec; default: the problem's current u)."""
        if u is None:
            return float(self.l_u.dot(compat.petsc_vec(self.problem.u)))
        if isinstance(u, PETSc.Vec):
            return float(self.l_u.dot(u))
        lu = self.l_u.array_r
        return float(self.l_u.comm.tompi4py().allreduce(np.dot(lu, np.asarray(u)[: len(lu)])))

    # -- step bookkeeping -------------------------------------------------------------------
    def check_target(self) -> None:
        """Refuse a target that is not a finite number (`problem.solve` asks before it starts)."""
        require_finite("IndirectControl.target", self.target,
                       "a finite number (m): the prescribed l·u of the step")

    def ratio(self) -> float | None:
        """(target − c_n)/(c_n − c_{n−1}): the data ratio of the predictor (None: no increment)."""
        if self._dc_last == 0.0:
            return None
        return (self.target - self._c_committed) / self._dc_last

    def predict(self, s: float) -> None:
        """λ ← λ_n + s·Δλ_last (the problem moves u alike)."""
        self.constant.value = self._lam_committed + s * self._dlam_last

    def commit(self) -> None:
        """Record the converged step: the load parameter λ and the controlled measure, with their
        increments."""
        lam, c = float(self.constant.value), self.value()
        self._dlam_last, self._lam_committed = lam - self._lam_committed, lam
        self._dc_last, self._c_committed = c - self._c_committed, c

    def reject(self) -> None:
        """Set λ back to its committed value."""
        self.constant.value = self._lam_committed

    def to_meta(self) -> dict[str, float]:
        """The committed λ [m], the measure c = l·u and their last increments, for a checkpoint."""
        return {"lambda": self._lam_committed, "dlambda": self._dlam_last,
                "c": self._c_committed, "dc": self._dc_last}

    def load_meta(self, d: Mapping[str, float]) -> None:
        """Restore what `to_meta` returned (and set λ to its committed value)."""
        self._lam_committed, self._dlam_last = float(d["lambda"]), float(d["dlambda"])
        self._c_committed, self._dc_last = float(d["c"]), float(d["dc"])
        self.constant.value = self._lam_committed

    # -- the bordered Newton loop ------------------------------------------------------------
    def iterate(self, problem: ControlledProblem, x: PETSc.Vec) -> tuple[int, int, list[float]]:
        """Newton on [r(u, λ); l·u − target] from x (updated in place) → (reason, iterations,
        residual norms)."""
        a, w, db = x.duplicate(), x.duplicate(), x.duplicate()
        ksp, norms = problem.linear_solver, []
        try:
            for it in range(self.max_it + 1):
                b = problem.residual(x)
                norm = b.norm()
                norms.append(float(norm))
                if not np.isfinite(norm):
                    return DIVERGED_NAN, it, norms
                if norm <= problem.tolerance and it > 0:
                    return CONVERGED, it, norms
                if it > 0 and self.divtol > 0 and norm > self.divtol * norms[0]:
                    return DIVERGED_DTOL, it, norms
                if it == self.max_it:
                    return DIVERGED_MAX_IT, it, norms
                ksp.setOperators(problem.jacobian(x))
                ksp.solve(b, a)
                a.scale(-1.0)
                self._unit_lifting(problem, w, db)
                ksp.solve(w, db)
                lx = self._l_x
                dlam = (self.target - lx.dot(x) - lx.dot(a)) / lx.dot(db)
                x.axpy(1.0, a)
                x.axpy(dlam, db)
                self.constant.value = float(self.constant.value) + dlam
        finally:
            for v in (a, w, db):
                v.destroy()

    def sensitivity(self) -> float:
        """dc/dλ of the tangent: l·b with K b = −∂r/∂λ, K the Jacobian the linear solver last
        factored (one extra solve).  Grows without bound towards a snap-back, where λ turns
        back while c goes on: a sign to take over before the steps start failing."""
        problem = self.problem
        w, b = self._l_x.duplicate(), self._l_x.duplicate()
        try:
            self._unit_lifting(problem, w, b)
            problem.linear_solver.solve(w, b)
            return float(self._l_x.dot(b))
        finally:
            w.destroy()
            b.destroy()

    def _unit_lifting(self, problem, w, work):
        """w = −∂r/∂λ: the lifting of the Dirichlet values at λ = 1 minus that at λ = 0 (the
        residual is affine in λ; the difference takes out any other non-zero Dirichlet value).
        `work` is overwritten."""
        lam = float(self.constant.value)
        try:
            self.constant.value = 1.0
            problem.lift_dirichlet(w)
            self.constant.value = 0.0
            w.axpy(-1.0, problem.lift_dirichlet(work))
        finally:
            self.constant.value = lam


def _moves_dirichlet_values(problem, constant):
    """True when a change of `constant` changes some Dirichlet value of `problem` (a norm over
    all ranks, so every rank gives the same answer)."""
    lam = float(constant.value)
    g = [compat.petsc_vec(problem.u).duplicate() for _ in range(2)]
    try:
        for v, value in zip(g, (lam, lam + 1.0)):
            with v.localForm() as local:
                local.set(0.0)
            constant.value = value
            compat.set_bc(v, problem.bcs)
        g[1].axpy(-1.0, g[0])
        return g[1].norm() > 0.0
    finally:
        constant.value = lam
        for v in g:
            v.destroy()
