"""Plane-strain small-strain plasticity with the granular return map, driven by a PETSc SNES.

A dolfinx user brings the displacement space, Dirichlet conditions and tractions::

    from fenics_granular.fem import (PlasticityProblem, displacement_space, rectangle_sample,
                                     platen_bcs, lateral_pressure)
    from fenics_granular.material import triaxial_calibration

    sample = rectangle_sample(h=10e-3)                     # 80 × 140 mm, metres inside
    V = displacement_space(sample.mesh)                    # vector P2
    platens = platen_bcs(V, sample)                        # smooth; platens.top is a Constant [m]
    _, tractions = lateral_pressure(sample, 105e3)         # [Pa], t = −p n on left and right
    problem = PlasticityProblem(V, triaxial_calibration(), platens.bcs, tractions,
                                initial_stress=[-105e3, -210e3, -105e3, 0.0])
    for step in range(1, 11):
        platens.top.value = -1e-4 * step                   # top displacement [m]
        result = problem.solve(dt=1.0)                     # StepResult
        if not result.converged:
            problem.reject()                               # u and state as before the step
            break
        problem.commit()
        axial_stress = problem.reaction(platens.top_facets, 1) / sample.width   # [Pa]
    fields = problem.cell_averages()                       # DG0 Functions: eps_s, mu_bar, ...

API: `solve(dt, predictor=True, control=None) -> StepResult` (converged, iterations, residual_norms,
reason, reason_name, return_map_failures, linear_iterations, force_scale, times), `commit()`,
`reject()`, `reaction(facets, component)` [N/m], `cell_averages()` → DG0 Functions,
`point_fields()` → per-point arrays, `checkpoint()` / `restore(arrays)`, `residual_vector(x)` / `jacobian_matrix(x)` (tests);
attributes `u`, `state` (committed `material.State`), `current` / `committed` (`Update`s),
`rule` (`QuadratureRule`: point_cells, coordinates, volumes), `snes`, `options`.  PETSc
options: `petsc_options={"ksp_type": "gmres", ...}` or unprefixed `-snes_*/-ksp_*/-pc_*`
entries in the PETSc options database (see `fenics_granular.fem.snes`).

Data flow per Newton iteration (one SNES function evaluation): displacement → strain at the
Gauss points (dolfinx Expression, Mandel rows [xx, yy, zz = 0, √2 xy]) → `material.return_map`
→ stress (in-plane part in a 3-component quadrature function) and consistent tangent (its
in-plane 3×3 block, rows/cols xx, yy, √2xy, in a 9-component *vector* quadrature function —
a (3, 3) TensorElement would be silently symmetrised, and the tangent is not symmetric).  The
Jacobian form uses that tangent explicitly (the derivative through a quadrature coefficient
is zero in UFL).  The state is committed only by `commit()` after a converged step.

Choices, and why:
- P2 displacement by default: plastic flow ties the volumetric strain to the shear strain
  (εv = β εs, isochoric once β → 0) at every Gauss point.  P1 triangles have one point per
  cell and about one node (two dofs) per two cells: as many constraints as dofs, so the mesh
  locks.  P2 triangles with the 3-point rule (degree 2, exact for the elastic stiffness) have
  about 4 dofs per cell against 3 constraints, and resolve band gradients better.
- Apex points (σ = 0) have a zero tangent; the *Jacobian only* gets `apex_stiffness`·C there
  so MUMPS does not see a singular matrix.  The residual is exact, so the converged answer
  does not depend on it; only the Newton rate near apex points does.
- Stopping: ‖r‖ <= max(snes_atol, snes_rtol·max(‖r0‖, ‖f_int‖)) with f_int the internal
  force vector at the start of the step: with a good predictor ‖r0‖ alone can be so small that
  snes_rtol·‖r0‖ falls below the round-off of the local return map.  Success means SNES
  converged reason > 0 *and* no local return-map failure at the final iterate.
  A failed local return (or a non-finite strain) makes the residual NaN, so SNES stops at once
  with DIVERGED_FNORM_NAN and the caller can cut the step.

Heterogeneity: `zones=[(cells, Material), ...]` gives other materials to some local cells
(e.g. a weak disc from `mesh.cells_in_disc`); the return map runs once per material on its
own subset of points.  Per-point arrays (`rule.point_cells`, `rule.coordinates`,
`rule.volumes`, `current`, `state`) hold the owned Gauss points of this rank in dof order.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import ufl
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.fem.petsc

from ..errors import ParameterError, require
from ..material.return_map import State
from ..material.tensors import p_q
from . import compat, snes as snes_setup
from .boundary import boundary_indicator
from .constitutive import IN_PLANE, MaterialPoints
from .quadrature import QuadratureRule, default_degree

SQRT2 = np.sqrt(2.0)


def displacement_space(mesh, degree=2):
    """Vector Lagrange space of the displacement [m], P2 by default (see module docstring)."""
    return compat.lagrange_space(mesh, degree, shape=(mesh.geometry.dim,))


def mandel_strain(u):
    """In-plane Mandel strain [εxx, εyy, √2 εxy] of a 2D displacement (UFL)."""
    e = ufl.sym(ufl.grad(u))
    return ufl.as_vector([e[0, 0], e[1, 1], SQRT2 * e[0, 1]])


@dataclass
class StepResult:
    """Outcome of one `solve(dt)`.  residual_norms: SNES residual 2-norm per iteration,
    starting with the initial one [N/m]; reason: SNES converged reason (> 0 converged);
    force_scale: ‖∫σ:ε(v)‖ at the start [N/m]; converged means ‖r‖ <= max(snes_atol,
    snes_rtol·max(‖r0‖, force_scale)) — relative to the forces, not only to the predictor's ‖r0‖;
    times [s]: constitutive (strain evaluation + return map), assembly, solve (the rest)."""

    converged: bool
    iterations: int
    residual_norms: list
    reason: int
    reason_name: str
    return_map_failures: int
    linear_iterations: int
    force_scale: float
    times: dict = field(default_factory=dict)


class PlasticityProblem:
    """See the module docstring.

    V: vector Lagrange space (`displacement_space`); material: `Material` of every cell;
    bcs: dolfinx DirichletBCs on V (their values may change between steps); tractions: list of
    (UFL vector [Pa], measure) pairs, −∫ t·v ds in the residual; body_force: UFL vector [N/m³]
    or None; initial_stress: Mandel row [xx, yy, zz, √2xy] [Pa], an (N, 4) array over the owned
    points, or a callable coords (N, 2) → (N, 4); zones: [(local cells, Material), ...];
    quadrature_degree: default `default_degree`; petsc_options: dict, see `snes`;
    apex_stiffness: fraction of C kept in the Jacobian at apex points."""

    def __init__(self, V, material, bcs=(), tractions=(), *, body_force=None, initial_stress=None,
                 zones=(), quadrature_degree=None, petsc_options=None, options_prefix=None,
                 apex_stiffness=1e-6):
        require("apex_stiffness", apex_stiffness, np.isfinite(apex_stiffness) and apex_stiffness >= 0, ">= 0")
        self.V, self.mesh = V, V.mesh
        self.comm = V.mesh.comm
        self.bcs = list(bcs)
        self.apex_stiffness = float(apex_stiffness)
        degree = quadrature_degree or default_degree(self.mesh, compat.element_degree(V))
        self.rule = rule = QuadratureRule(self.mesh, degree)

        self.u = dolfinx.fem.Function(V, name="displacement")
        self.sigma = rule.function(3, "stress")
        self.tangent = rule.function(9, "tangent")
        self.state = State.initial(rule.size, 4, stress=self._initial_stress(initial_stress))
        self.points = MaterialPoints(rule, material, zones, self.state)
        self._u_committed = self.u.x.array.copy()
        self._strain_expr = rule.compile(mandel_strain(self.u))

        v, du = ufl.TestFunction(V), ufl.TrialFunction(V)
        T = ufl.as_matrix([[self.tangent[3 * i + j] for j in range(3)] for i in range(3)])
        residual = ufl.inner(self.sigma, mandel_strain(v)) * rule.dx
        for t, ds in tractions:
            residual -= ufl.inner(t, v) * ds
        if body_force is not None:
            residual -= ufl.inner(body_force, v) * ufl.dx(domain=self.mesh)
        self._v, self._residual_ufl = v, residual
        self.F_form = dolfinx.fem.form(residual)
        self._f_int_form = dolfinx.fem.form(ufl.inner(self.sigma, mandel_strain(v)) * rule.dx)
        self.J_form = dolfinx.fem.form(ufl.inner(ufl.dot(T, mandel_strain(du)), mandel_strain(v)) * rule.dx)
        self._reaction_forms = {}

        self.options = snes_setup.merged_options(petsc_options)
        self.snes = snes_setup.create_snes(self.comm, self.options, options_prefix)
        self.rtol, self.atol = self.snes.getTolerances()[:2]
        self._b = dolfinx.fem.petsc.create_vector(self.F_form)
        self._A = dolfinx.fem.petsc.create_matrix(self.J_form)
        self._A.setNearNullSpace(snes_setup.rigid_body_modes(V))
        self._x = compat.petsc_vec(self.u).copy()
        self.snes.setFunction(self._snes_function, self._b)
        self.snes.setJacobian(self._snes_jacobian, self._A)
        self.snes.setMonitor(lambda _snes, _it, norm: self._norms.append(float(norm)))

        self.dt = 1.0
        self._du_last, self._dt_last = None, 1.0
        self._state_prev = self.state.copy()       # before the last commit (for checkpoints)
        self._norms, self._times = [], {}
        self._x_seen, self._failures = None, 0
        # Trials: of the current solve (None outside one) and of the last commit; the first
        # committed one is an elastic zero-increment map of the initial state
        self.trial = self._tangent_pending = None
        self.committed_trial = self.points.return_map(self.state.strain, 1.0)
        self.points.write(self.committed_trial, self.sigma, self.tangent, self.apex_stiffness)
        self.last_result = None

    # -- set-up helpers -------------------------------------------------------------------
    def _initial_stress(self, s0):
        if s0 is None:
            return None
        if callable(s0):
            s0 = s0(self.rule.coordinates)
        s0 = np.asarray(s0, dtype=float)
        require("initial_stress shape", s0.shape, s0.shape in ((4,), (self.rule.size, 4)),
                f"(4,) or ({self.rule.size}, 4): Mandel [xx, yy, zz, sqrt2*xy] in Pa")
        return s0

    @property
    def update(self):
        """Merged `Update` of the last return map of the current solve (None outside one)."""
        return None if self.trial is None else self.trial.update

    @property
    def committed(self):
        """Merged `Update` of the last committed step (or the initial state)."""
        return self.committed_trial.update

    @property
    def current(self):
        """The last solved values if a solve is pending, else the committed ones."""
        return (self.trial or self.committed_trial).update

    # -- constitutive update ---------------------------------------------------------------
    def _constitutive(self, x):
        """u ← x, strains at the points, return map, stress/tangent written; failures counted."""
        x.copy(compat.petsc_vec(self.u))
        self.u.x.scatter_forward()
        rows = np.zeros((self.rule.size, 4))
        rows[:, IN_PLANE] = self.rule.evaluate(self._strain_expr)
        try:
            trial = self.points.return_map(rows, self.dt, guess=self.trial)
            failed = trial.failed
        except ParameterError:       # non-finite strain: a diverging Newton iterate
            trial, failed = None, 1
        self._failures = self.comm.allreduce(failed)
        if trial is not None:
            # the tangent waits for the Jacobian callback: the last residual of a step needs none
            self.points.write_stress(trial, self.sigma)
        self._tangent_pending = trial
        self.trial = trial
        self._x_seen = x.array_r.copy()

    # -- SNES callbacks --------------------------------------------------------------------
    def _timed(self, key, fn, *args):
        t = time.perf_counter()
        fn(*args)
        self._times[key] = self._times.get(key, 0.0) + time.perf_counter() - t

    def _snes_function(self, _snes, x, b):
        self._timed("constitutive", self._constitutive, x)
        self._timed("assembly", self._assemble_residual, x, b)

    def _assemble_residual(self, x, b):
        with b.localForm() as loc:
            loc.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, self.F_form)
        compat.apply_lifting(b, [self.J_form], [self.bcs], [x], -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, self.bcs, x, -1.0)
        if self._failures:
            b.set(np.nan)

    def _snes_jacobian(self, _snes, x, A, _P):
        if self._x_seen is None or not np.array_equal(self._x_seen, x.array_r):
            self._timed("constitutive", self._constitutive, x)
        if self._tangent_pending is not None:
            self._timed("constitutive", self.points.write_tangent, self._tangent_pending, self.tangent,
                        self.apex_stiffness)
            self._tangent_pending = None
        self._timed("assembly", self._assemble_jacobian, A)

    def _assemble_jacobian(self, A):
        A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(A, self.J_form, self.bcs)
        A.assemble()

    # -- public API ------------------------------------------------------------------------
    def solve(self, dt, predictor=True, control=None):
        """One load step of length `dt` [s] from the committed state to the current BC values
        (or, with an `fem.control.IndirectControl`, to its target: its λ is then solved for).

        Initial guess (`predictor`): the committed displacement plus the last committed
        increment scaled by dt/dt_last (a homogeneous path stays homogeneous), or, before the
        first commit, one linear solve with the committed tangent (a bare jump of the Dirichlet
        values strains only the boundary layer and Newton may cycle there); then the new
        Dirichlet values.  Runs SNES and returns a `StepResult`.  Neither `state` nor the
        committed displacement changes: call `commit()` (after a converged step) or `reject()`."""
        require("dt", dt, np.isfinite(dt) and dt > 0, "> 0 (s)")
        self.dt = float(dt)
        self._norms, self._times, self._x_seen, self.trial = [], {}, None, None
        self._tangent_pending = None
        t0 = time.perf_counter()
        self.u.x.array[:] = self._u_committed
        f_ref = self._internal_force_norm()       # also writes the committed stress and tangent
        if predictor and self._du_last is not None:
            self.u.x.array[:] += (self.dt / self._dt_last) * self._du_last
        elif predictor:
            self._tangent_predictor()
        compat.set_bc(compat.petsc_vec(self.u), self.bcs)
        self.u.x.scatter_forward()
        compat.petsc_vec(self.u).copy(self._x)
        tol = max(self.atol, self.rtol * f_ref)
        self.snes.setTolerances(atol=tol)
        its = lin = 0
        try:
            if control is None:
                self.snes.solve(None, self._x)
                reason, its = self.snes.getConvergedReason(), self.snes.getIterationNumber()
                lin = self.snes.getLinearSolveIterations()
            else:
                reason, its = control.iterate(self._x, tol)
        except PETSc.Error:           # e.g. a factorisation error inside MUMPS
            reason = PETSc.SNES.ConvergedReason.DIVERGED_LINEAR_SOLVE
        total = time.perf_counter() - t0
        if not np.array_equal(self._x_seen, self._x.array_r):
            self._constitutive(self._x)
        ok = (reason > 0 and self._failures == 0 and self.trial is not None
              and all(np.isfinite(self._norms)))
        times = dict(self._times)
        times["solve"] = total - sum(times.values())
        self.last_result = StepResult(bool(ok), int(its), list(self._norms), int(reason),
                                      snes_setup.reason_name(reason), int(self._failures), int(lin), f_ref, times)
        return self.last_result

    def _tangent_predictor(self):
        """u ← u − J⁻¹ r(u) with the committed stress and tangent (no return map)."""
        x = compat.petsc_vec(self.u)
        b, d = self._b.duplicate(), x.duplicate()
        self._failures = 0
        self._timed("assembly", self._assemble_residual, x, b)
        self._timed("assembly", self._assemble_jacobian, self._A)
        ksp = self.snes.getKSP()
        ksp.setOperators(self._A)
        ksp.solve(b, d)
        x.axpy(-1.0, d)
        self.u.x.scatter_forward()
        b.destroy()
        d.destroy()

    def _internal_force_norm(self):
        """‖∫ σ:ε(v) dx‖ at the committed stress: the force scale of the convergence test."""
        self.points.write(self.committed_trial, self.sigma, self.tangent, self.apex_stiffness)
        b = dolfinx.fem.petsc.assemble_vector(self._f_int_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        norm = b.norm()
        b.destroy()
        return norm

    def commit(self):
        """Accept the last converged step: state and committed displacement advance."""
        require("commit", "after a non-converged solve", self.last_result is not None
                and self.last_result.converged, "a converged solve() before commit()")
        self._state_prev = self.state.copy()
        self.state.commit(self.trial.update)
        self.points.refresh()
        self._du_last = self.u.x.array - self._u_committed
        self._dt_last = self.dt
        self._u_committed[:] = self.u.x.array
        self.committed_trial, self.trial = self.trial, None
        self.last_result = None

    def checkpoint(self):
        """The committed step as a dict of numpy arrays of this rank (see `restore`)."""
        from .checkpoint import checkpoint
        return checkpoint(self)

    def restore(self, arrays):
        """Continue from `checkpoint()` arrays of the same mesh (all ranks' rows concatenated,
        any partition; see `fem.checkpoint`)."""
        from .checkpoint import restore
        restore(self, arrays)

    def reject(self):
        """Drop the last step: displacement, stress and fields back to the committed ones."""
        self.u.x.array[:] = self._u_committed
        self.points.write(self.committed_trial, self.sigma, self.tangent, self.apex_stiffness)
        self.trial, self.last_result = None, None

    def residual_vector(self, x):
        """The SNES residual at displacement vector `x` (return map from the committed state
        over the current dt; rows of Dirichlet dofs hold x − g).  For tests and analysis."""
        b = self._b.duplicate()
        self._snes_function(None, x, b)
        return b

    def jacobian_matrix(self, x):
        """The assembled Jacobian at `x` (a new Mat; Dirichlet rows/cols are identity)."""
        A = self._A.duplicate()
        self._snes_jacobian(None, x, A, A)
        return A

    def point_fields(self, upd=None):
        """Per-point arrays (N,) of the current (last solved or committed) values:
        eps_s, eps_v, rate [1/s], mu_bar, beta, p, q [Pa], regime (0 elastic, 1 cone, 2 apex)."""
        upd = upd or self.current
        p, q = p_q(upd.stress)
        return {"eps_s": upd.eps_s, "eps_v": upd.eps_v, "rate": upd.rate, "mu_bar": upd.mu_bar,
                "beta": upd.beta, "p": p, "q": q, "regime": upd.regime.astype(float)}

    def cell_averages(self, names=None):
        """DG0 Functions (name → Function) of the cell averages of `point_fields` (`output`)."""
        from .output import cell_averages
        return cell_averages(self, names)

    def reaction(self, facets, component=1):
        """Total force [N per m of thickness] that the sample's stress (minus applied loads)
        puts on the boundary `facets` in direction `component`: the residual tested with a
        function that is 1 on the dofs of those facets (the lifting), summed over ranks.
        For the top platen, reaction/width is the global axial stress (< 0 in compression)."""
        key = (component, hash(np.asarray(facets).tobytes()))
        if key not in self._reaction_forms:
            w = boundary_indicator(self.V, facets, component)
            form = dolfinx.fem.form(ufl.replace(self._residual_ufl, {self._v: w}))
            self._reaction_forms[key] = (w, form)
        _, form = self._reaction_forms[key]
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(form))

