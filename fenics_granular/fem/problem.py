"""Plane-strain small-strain plasticity at the Gauss points, driven by a PETSc SNES.

A dolfinx user brings the displacement space, a law (any `material.law.Law`, or a `Material`
whose `.law` is its model variant), Dirichlet conditions and tractions, then runs the load
loop — see `demos/compression_api.py` for the whole story and `demos/` for more::

    problem = PlasticityProblem(V, material, bcs, tractions, initial_stress=[sr, sa, sr, 0.0])
    for k in range(1, n + 1):
        top.value = -1e-4 * k                     # new boundary data [m]
        result = problem.solve(dt=1.0)            # StepResult; nothing committed yet
        if not result.converged:
            problem.reject()                      # back to the committed step
            break
        problem.commit()

Data flow per Newton iteration (one SNES function evaluation): displacement → strain at the
Gauss points (a dolfinx Expression, Mandel rows [xx, yy, zz = 0, √2 xy]) → each zone's
`law.evaluate` → stress (in-plane part, a 3-component quadrature function); in the Jacobian
callback the consistent tangent's in-plane 3×3 block goes to a 9-component *vector*
quadrature function (a (3, 3) TensorElement is silently symmetrised in dolfinx 0.5, and a
non-associative tangent is not symmetric).  The Jacobian form uses that tangent explicitly
(the derivative through a quadrature coefficient is zero in UFL).

Choices, and why:

- The initial guess follows the loading, not dt (`fem.predictor`): the last increment scaled
  by the ratio of the boundary-data increments, the committed state when the data did not
  change (the first step of a hold), the hold's own motion scaled by dt on its later steps
  (creep under a held load), one linear solve with the committed tangent otherwise.
- P2 displacement by default: plastic flow ties εv to εs at every Gauss point; P1 triangles
  have about as many such constraints as dofs and lock.
- Degenerate points (the law's `degenerate` mask, e.g. the apex σ = 0 of a cohesionless cone,
  whose tangent is zero) get `apex_stiffness`·C in the Jacobian only, so MUMPS never sees a
  singular matrix; the residual is exact, so the converged answer does not depend on it.
- Stopping: ‖r‖ <= max(snes_atol, snes_rtol·f_ref) with f_ref the larger norm of the internal
  force vector (reactions included) at the committed and at the predicted state — not ‖r0‖,
  which a good predictor makes so small that snes_rtol·‖r0‖ falls below the round-off of the
  local solves; and not the committed state alone, which has no forces after a stress-free
  start.  Success: SNES reason > 0 *and* no local failure at the final
  iterate.  A local failure (or a non-finite strain) makes the residual NaN, so SNES stops at
  once with DIVERGED_FNORM_NAN and the caller can cut the step.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from petsc4py import PETSc

from ..errors import require
from . import block_solvers, compat, inputs, solver_setup
from .committed_step import CommittedStep
from .constitutive import IN_PLANE
# displacement_space, mandel_strain: importable from here as before
from .equations import PlasticEquations, displacement_space, mandel_strain  # noqa: F401
from .petsc_options import merged_options, release
from .predictor import BoundaryData

if TYPE_CHECKING:
    from .control import IndirectControl
    from collections.abc import Callable, Iterable, Mapping

    import numpy.typing as npt
    import ufl

    import dolfinx.fem

    from ..material.law import Law
    from ..material.params import Material

PREDICTORS = ("auto", "tangent", "none")


@dataclass
class StepResult:
    """Outcome of one `solve(dt)`.  residual_norms: residual 2-norm per iteration, the initial
    one first [N/m]; reason: SNES converged reason (> 0 converged) and its name; force_scale:
    ‖f_int‖ at the start [N/m]; predictor: "extrapolate", "relax", "hold", "tangent" or "none";
    times [s]: constitutive (strain evaluation + laws), assembly, solve (the rest)."""

    converged: bool
    iterations: int
    residual_norms: list
    reason: int
    reason_name: str
    return_map_failures: int
    linear_iterations: int
    force_scale: float
    predictor: str = "none"
    times: dict = field(default_factory=dict)


class PlasticityProblem(CommittedStep, PlasticEquations):
    """V: vector Lagrange space (`displacement_space`); law: a `Law` (or `Material`) of every
    cell; bcs: dolfinx DirichletBCs on V (their values may change between steps); tractions:
    (UFL vector [Pa], measure) pairs; body_force: UFL vector [N/m³] or None; initial_stress:
    Mandel row [xx, yy, zz, √2xy] [Pa], an (N, 4) array over the owned points, or a callable
    coords (N, 2) → (N, 4), on or inside every law's yield surface (`inputs`); zones:
    [(local cells, law), ...] (later zones win); quadrature_degree: default `default_degree`;
    petsc_options: dict, see `petsc_options` (check_options: warn of misspelled names there,
    an `OptionWarning` per near miss); apex_stiffness: fraction of C kept in the Jacobian at the
    laws' degenerate points; nonlocal_degree: the Lagrange degree of the nonlocal field ε̄
    (`fem.nonlocal_field`), made when the laws have a `nonlocal_variable` (e.g.
    `material.gradient.GradientLaw`): then every zone's law must be nonlocal too, with one
    internal length (refused by name otherwise); ε̄ is `problem.field.function`;
    linear_solver: None (the options decide: MUMPS LU by default) or the name of a
    `fem.block_solvers.SOLVERS` entry for the [u, ε̄] block tangent of a nonlocal problem (e.g.
    "fieldsplit", for problems whose LU factor does not fit; its options below
    `petsc_options`, which may tune it: ``ksp_rtol``, ``fieldsplit_u_pc_type``, ...)."""

    def __init__(self, V: dolfinx.fem.FunctionSpace, law: Law | Material,
                 bcs: Iterable[compat.DirichletBC] = (),
                 tractions: Iterable[tuple[ufl.core.expr.Expr, ufl.Measure]] = (), *,
                 body_force: ufl.core.expr.Expr | None = None,
                 initial_stress: (npt.ArrayLike | Callable[[np.ndarray], npt.ArrayLike]
                                  | None) = None,
                 zones: Iterable[tuple[npt.ArrayLike, Law | Material]] = (),
                 quadrature_degree: int | None = None,
                 petsc_options: Mapping[str, str | float | bool] | None = None,
                 options_prefix: str | None = None, check_options: bool = False,
                 apex_stiffness: float = 1e-6, nonlocal_degree: int = 1,
                 linear_solver: str | None = None) -> None:
        super().__init__(V, law, bcs, tractions, body_force, initial_stress, zones,
                         quadrature_degree, apex_stiffness, nonlocal_degree)
        base = self._check_linear_solver(linear_solver)
        krylov = linear_solver not in (None, "mumps")       # a Krylov solver of the block tangent
        self.options = merged_options(petsc_options, base)
        self.snes = solver_setup.create_snes(self.comm, self.options, options_prefix,
                                             check_options)
        if krylov:
            block_solvers.attach(self.snes.getKSP(), linear_solver, self._A, V)
        self.rtol, self.atol = self.snes.getTolerances()[:2]
        # in the database until the first solve has read them; a Krylov block solver keeps its
        # own (GAMG's levels and the split's inner solvers read theirs at every set-up: PETSc's
        # defaults otherwise, e.g. the Chebyshev estimate)
        self._options_pending = not krylov
        self._x = self._b.duplicate()
        self.snes.setFunction(self._snes_function, self._b)
        self.snes.setJacobian(self._snes_jacobian, self._A)
        self.snes.setMonitor(lambda _snes, _it, norm: self._norms.append(float(norm)))
        self.loads = BoundaryData(self.bcs, self._external, self._bu, compat.petsc_vec(self.u))
        self._u_committed = self.u.x.array.copy()
        self._du_last, self._dt_last = None, 1.0
        self._norms, self._data = [], None
        self._scale_pending, self.force_scale, self.tolerance = False, 0.0, self.atol
        inputs.check_admissible(self.comm, self.state.stress, self.committed.stress,
                                self.rule.coordinates)
        self._prev_state = self._copy_state()
        self.points.write_stress(self.committed_trial, self.sigma)
        self.last_result = None
        solver_setup.check_constrained(self.V, self.bcs, self._rigid)

    def _check_linear_solver(self, name):
        """The options of `linear_solver` `name` (None: none), refused by name unless a
        `block_solvers.SOLVERS` entry, and for a problem without a nonlocal field unless
        "mumps" (the others are solvers of the block tangent)."""
        if name is None:
            return None
        require("linear_solver", name, name in block_solvers.SOLVERS,
                f"None or one of {sorted(block_solvers.SOLVERS)}")
        require("linear_solver", name, name == "mumps" or self.field is not None,
                "None or 'mumps' for a problem without a nonlocal field (the others solve the "
                "[u, eps_bar] block tangent; set petsc_options for the displacement's solver)")
        return block_solvers.solver_options(name)

    @property
    def committed_displacement(self) -> np.ndarray:
        """Displacement dof values of the committed step (a copy) [m]."""
        return self._u_committed.copy()

    @property
    def last_increment(self) -> np.ndarray | None:
        """Δu of the last committed step (a copy), None before the first commit."""
        return None if self._du_last is None else self._du_last.copy()

    @property
    def last_dt(self) -> float:
        """dt of the last committed step."""
        return self._dt_last

    @property
    def linear_solver(self) -> PETSc.KSP:
        """The KSP of the Newton iterations (its operator: `jacobian()`)."""
        return self.snes.getKSP()

    def _snes_function(self, _snes, x, b):
        # SNES updates only the owned entries of x; the lifting reads its ghosts too
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self._timed("constitutive", self._constitutive, x)
        if self._scale_pending and self._failures == 0:
            self._scale_pending = False
            self._set_force_scale(max(self.force_scale, self._internal_force_norm()))
        self._timed("assembly", self._assemble_residual, x, b)

    def _snes_jacobian(self, _snes, x, A, _P):
        if not self._seen(x):
            self._timed("constitutive", self._constitutive, x)
        if self._tangent_pending is not None:
            self._timed("constitutive", self.points.write_tangent, self._tangent_pending,
                        self.tangent, self.apex_stiffness)
            if self.field is not None:
                self._timed("constitutive", self.field.write, self._tangent_pending.parts,
                            self.points.zones, IN_PLANE)
            self._tangent_pending = None
        self._timed("assembly", self._assemble_jacobian, A)

    def residual(self, x: PETSc.Vec, out: PETSc.Vec | None = None) -> PETSc.Vec:
        """The residual at displacement vector `x` (laws from the committed state over the
        current dt; Dirichlet rows hold x − g), into `out` or the problem's own vector (which
        the next evaluation overwrites)."""
        b = self._b if out is None else out
        self._snes_function(None, x, b)
        return b

    def jacobian(self, x: PETSc.Vec, out: PETSc.Mat | None = None) -> PETSc.Mat:
        """The Jacobian at `x` (Dirichlet rows and columns identity), into `out` or the
        problem's own matrix — the operator of `linear_solver`."""
        A = self._A if out is None else out
        self._snes_jacobian(None, x, A, A)
        return A

    def residual_vector(self, x: PETSc.Vec) -> PETSc.Vec:
        """`residual(x)` into a new Vec (for tests and analysis; `destroy()` it when done:
        petsc4py here does not free a dropped Vec)."""
        return self.residual(x, self._b.duplicate())

    def jacobian_matrix(self, x: PETSc.Vec) -> PETSc.Mat:
        """`jacobian(x)` into a new Mat (for tests and analysis; `destroy()` it when done)."""
        return self.jacobian(x, self._A.duplicate())

    # -- the load step -----------------------------------------------------------------------
    def solve(self, dt: float, predictor: str | bool = "auto",
              control: IndirectControl | None = None) -> StepResult:
        """One load step of length `dt` [s] from the committed state to the present boundary
        data (or, with an `fem.control.IndirectControl`, to its target: its load parameter is
        then solved for).  dt sets the material's rates only; the initial guess follows the
        change of the boundary data (`predictor`: "auto", "tangent" or "none"; True = "auto",
        False = "none").  Neither the state nor the committed displacement changes: call
        `commit()` after a converged step, or `reject()`.  A problem without a time scale (a
        rate-independent law) still takes a dt: any dt > 0 gives the same answer, e.g. dt = 1
        per step (see `fem.boundaries`)."""
        t0 = time.perf_counter()
        kind = self._begin(dt, predictor, control)
        reason, its, lin = self._iterate(control)
        if self._options_pending and (its > 0 or kind == "tangent"):   # a linear solve read them
            release(self.snes.getOptionsPrefix(), self.options)
            self._options_pending = False
        if not self._seen(self._x):               # the state below must be that of the last x
            self._timed("constitutive", self._constitutive, self._x)
        total = time.perf_counter() - t0
        ok = (reason > 0 and self._failures == 0 and self.trial is not None
              and all(np.isfinite(self._norms)))
        times = dict(self._times)
        times["solve"] = total - sum(times.values())
        self.last_result = StepResult(bool(ok), int(its), list(self._norms), int(reason),
                                      solver_setup.reason_name(reason), int(self._failures),
                                      int(lin), self.force_scale, kind, times)
        return self.last_result

    def predict(self, dt: float, predictor: str | bool = "auto") -> PETSc.Vec:
        """The unknowns at the initial guess `solve(dt, predictor)` would start from (a copy),
        nothing iterated: e.g. for the Newton system `residual`/`jacobian` there.  Call
        `reject()` (or `solve`) afterwards."""
        self._begin(dt, predictor, None)
        return self._x.copy()

    def _begin(self, dt, predictor, control):
        """Checks, dt, the committed state and the predictor into self._x; returns its kind."""
        require("dt", dt, isinstance(dt, (int, float, np.floating)) and np.isfinite(dt) and dt > 0,
                "a finite number > 0 (s): the step's length in the material's time")
        mode = {True: "auto", False: "none"}.get(predictor, predictor)
        require("predictor", predictor, mode in PREDICTORS, f"one of {PREDICTORS} (or True/False)")
        data = self.loads.now()
        inputs.check_boundary_data(data)
        if control is not None:
            control.check_target()
        self.dt = float(dt)
        self._norms, self._times, self._x_seen, self.trial = [], {}, None, None
        self._tangent_pending = None
        self._set_force_scale(self._start_step())
        kind = self._predict(mode, control, data)
        compat.set_bc(compat.petsc_vec(self.u), self.bcs)
        self.u.x.scatter_forward()
        self._pack(self._x)
        self._scale_pending = True                # widened once more at the predicted state
        return kind

    def _start_step(self):
        """u ← committed, its stress into σ; returns ‖f_int‖ there."""
        self.u.x.array[:] = self._u_committed
        if self.field is not None:
            self.field.start()
        self.points.write_stress(self.committed_trial, self.sigma)
        return self._internal_force_norm()

    def _set_force_scale(self, f_ref):
        """The convergence test: ‖r‖ <= tolerance = max(snes_atol, snes_rtol·f_ref), f_ref the
        larger internal force norm of the committed and the predicted state (a stress-free
        start has none at the committed one)."""
        self.force_scale = f_ref
        self.tolerance = max(self.atol, self.rtol * f_ref)
        self.snes.setTolerances(atol=self.tolerance)

    def _predict(self, mode, control, data):
        """Initial guess of u (and of the control's parameter) from the boundary data `data`
        (`BoundaryData.now()`); returns what was done."""
        self._data = None if control is not None else data
        s = control.ratio() if control is not None else self.loads.ratio(self._data)
        self.points.follow_loading(s, self.dt, self._dt_last)
        if mode == "none":
            return "none"
        if mode == "auto" and s is not None and (s == 0.0 or self._du_last is not None):
            if control is not None:
                control.predict(s)
            if s == 0.0:
                if control is not None or not self.loads.holding:
                    return "relax"
                # a hold after a hold: its motion goes on at its rate
                self._extrapolate(self.dt / self._dt_last)
                return "hold"
            self._extrapolate(s)
            return "extrapolate"
        if control is not None:      # no bordered tangent predictor: start from the committed step
            return "none"
        self._tangent_predictor()
        return "tangent"

    def _extrapolate(self, s):
        """u (and the field) += s times the last committed increment."""
        self.u.x.array[:] += s * self._du_last
        if self.field is not None:
            self.field.extrapolate(s)

    def _tangent_predictor(self):
        """u (and the field) ← x − J⁻¹ r(x) with the committed stress and tangent (no law
        evaluation)."""
        x = compat.petsc_vec(self.u)
        if self.field is not None:          # the block unknowns: u and the field together
            x = self._x
            self._pack(x)
        b, d = self._b.duplicate(), x.duplicate()
        self._failures = 0
        self._timed("constitutive", self._write_committed)
        self._timed("assembly", self._assemble_residual, x, b)
        self._timed("assembly", self._assemble_jacobian, self._A)
        ksp = self.snes.getKSP()
        ksp.setOperators(self._A)
        ksp.solve(b, d)
        x.axpy(-1.0, d)
        self._unpack(x)
        b.destroy()
        d.destroy()

    def _write_committed(self):
        """The committed tangent (and coupling, source) into the forms' coefficients."""
        done = self.committed_trial
        self.points.write_tangent(done, self.tangent, self.apex_stiffness)
        if self.field is not None:
            self.field.write(done.parts, self.points.zones, IN_PLANE)
            self.field.write_source(done.parts, self.points.zones)

    def _iterate(self, control):
        """Newton from self._x → (reason, iterations, linear iterations)."""
        try:
            if control is not None:
                reason, its, norms = control.iterate(self, self._x)
                self._norms.extend(norms)
                return reason, its, its
            self.snes.solve(None, self._x)
            return (self.snes.getConvergedReason(), self.snes.getIterationNumber(),
                    self.snes.getLinearSolveIterations())
        except PETSc.Error:           # e.g. a factorisation error inside MUMPS
            return PETSc.SNES.ConvergedReason.DIVERGED_LINEAR_SOLVE, len(self._norms), 0

    def commit(self) -> None:
        """Accept the last converged step: state, committed displacement and data advance."""
        require("commit", "after a non-converged solve", self.last_result is not None
                and self.last_result.converged, "a converged solve() before commit()")
        self._prev_state = self._copy_state()
        self.points.commit(self.trial)
        self.loads.commit(self._data)
        self._du_last = self.u.x.array - self._u_committed
        self._dt_last = self.dt
        if self.field is not None:
            self.field.commit()
        self._u_committed[:] = self.u.x.array
        self.committed_trial, self.trial, self.last_result = self.trial, None, None
        self._x_seen = None

    def reject(self) -> None:
        """Drop the last step: displacement and stress back to the committed ones."""
        self.u.x.array[:] = self._u_committed
        if self.field is not None:
            self.field.start()
        self.points.write_stress(self.committed_trial, self.sigma)
        self.trial, self.last_result, self._x_seen = None, None, None
