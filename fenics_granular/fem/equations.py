"""The discrete equations of plane-strain plasticity at the Gauss points, and what they measure.

`PlasticEquations` holds the fields — the displacement u, the stress σ and the consistent
tangent as quadrature functions —, the laws bound to cells (`constitutive.LawPoints`), the
residual and Jacobian forms, and one evaluation: u → strain at the Gauss points → the laws →
σ (and, for the Jacobian, the tangent).  It knows nothing of load steps, predictors or SNES:
`problem.PlasticityProblem` builds the step on it.  Measures of a state (reactions, virtual
work, point fields, cell averages) live here because they are forms of the same fields.
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem
import dolfinx.fem.petsc

from ..errors import ParameterError, require
from ..material.law import LawState
from ..material.tensors import p_q
from . import compat, inputs, output, solver_setup
from .boundaries import boundary_indicator
from .constitutive import IN_PLANE, LawPoints
from .nonlocal_field import nonlocal_field, padded_modes
from .quadrature import QuadratureRule, default_degree

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Sequence

    import numpy.typing as npt

    import dolfinx.mesh

    from ..material.law import Law
    from ..material.params import Material
    from .constitutive import MergedResponse

SQRT2 = np.sqrt(2.0)


def displacement_space(mesh: dolfinx.mesh.Mesh, degree: int = 2) -> dolfinx.fem.FunctionSpace:
    """Vector Lagrange space of the displacement [m], P2 by default (`problem` says why)."""
    return compat.lagrange_space(mesh, degree, shape=(mesh.geometry.dim,))


def mandel_strain(u: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
    """In-plane Mandel strain [εxx, εyy, √2 εxy] of a 2D displacement (UFL)."""
    e = ufl.sym(ufl.grad(u))
    return ufl.as_vector([e[0, 0], e[1, 1], SQRT2 * e[0, 1]])


class PlasticEquations:
    """The fields, forms and one evaluation of `PlasticityProblem` (see there for the
    arguments; this base checks and binds them).  Fields: `u` (displacement, a Function of V),
    and `field`, the nonlocal field (`nonlocal_field.NonlocalField`) when the laws are nonlocal
    (None otherwise): ``field.function`` is ε̄, a Lagrange Function of `nonlocal_degree` named
    ``eps_s_nonlocal`` (write it with `output.FieldWriter`)."""

    def __init__(self, V: dolfinx.fem.FunctionSpace, law: Law | Material,
                 bcs: Iterable[compat.DirichletBC],
                 tractions: Iterable[tuple[ufl.core.expr.Expr, ufl.Measure]],
                 body_force: ufl.core.expr.Expr | None,
                 initial_stress: npt.ArrayLike | Callable[[np.ndarray], npt.ArrayLike] | None,
                 zones: Iterable[tuple[npt.ArrayLike, Law | Material]],
                 quadrature_degree: int | None, apex_stiffness: float,
                 nonlocal_degree: int = 1) -> None:
        require("apex_stiffness", apex_stiffness,
                np.isfinite(apex_stiffness) and apex_stiffness >= 0, ">= 0")
        inputs.check_space(V)
        tractions = inputs.check_loads(tractions, body_force)
        self.V, self.mesh, self.comm = V, V.mesh, V.mesh.comm
        self.bcs = inputs.check_bcs(bcs)
        zones = inputs.check_zones(self.comm, zones, compat.num_local_cells(self.mesh))
        self.apex_stiffness = float(apex_stiffness)
        require("quadrature_degree", quadrature_degree, quadrature_degree is None
                or (isinstance(quadrature_degree, (int, np.integer)) and quadrature_degree >= 1),
                "None (the default rule) or an integer >= 1")
        degree = quadrature_degree or default_degree(self.mesh, compat.element_degree(V))
        self.rule = rule = QuadratureRule(self.mesh, degree)
        self.u = dolfinx.fem.Function(V, name="displacement")
        self.sigma = rule.function(3, "stress")
        self.tangent = rule.function(9, "tangent")
        s0 = inputs.initial_stress(self.comm, initial_stress, rule.coordinates)
        self.points = LawPoints(rule, law, zones, s0)
        self.field = nonlocal_field([law] + [zl for _, zl in zones], rule, nonlocal_degree)
        self._strain_expr = rule.compile(mandel_strain(self.u))
        self._build_forms(tractions, body_force)
        self._bu = dolfinx.fem.petsc.create_vector(self.F_form)
        self._rigid = solver_setup.rigid_body_modes(V)
        if self.field is None:
            self._b, self._A = self._bu, dolfinx.fem.petsc.create_matrix(self.J_form)
            self._A.setNearNullSpace(self._rigid)
        else:
            self._build_field_forms()
            self._b = dolfinx.fem.petsc.create_vector_block([self.F_form, self._F_field])
            self._A = dolfinx.fem.petsc.create_matrix_block(self._J_blocks)
            self._A.setNearNullSpace(padded_modes(self._rigid, self._b))
        self.dt = 1.0
        self._times, self._x_seen, self._failures = {}, None, 0
        # the committed step's response; the first is an elastic zero-increment evaluation
        self.trial = self._tangent_pending = None
        self.committed_trial = self.points.evaluate(self.points.state_arrays()["strain"], 1.0)

    def _build_forms(self, tractions, body_force):
        rule, V = self.rule, self.V
        v, du = ufl.TestFunction(V), ufl.TrialFunction(V)
        T = ufl.as_matrix([[self.tangent[3 * i + j] for j in range(3)] for i in range(3)])
        internal = ufl.inner(self.sigma, mandel_strain(v)) * rule.dx
        external = None
        for t, ds in tractions:
            external = ufl.inner(t, v) * ds if external is None else external + ufl.inner(t, v) * ds
        if body_force is not None:
            fb = ufl.inner(body_force, v) * ufl.dx(domain=self.mesh)
            external = fb if external is None else external + fb
        self._v, self._external = v, external
        self._residual_ufl = internal if external is None else internal - external
        self.F_form = dolfinx.fem.form(self._residual_ufl)
        self._f_int_form = dolfinx.fem.form(internal)
        self.J_form = dolfinx.fem.form(
            ufl.inner(ufl.dot(T, mandel_strain(du)), mandel_strain(v)) * rule.dx)
        self._reaction_forms, self._work_forms = {}, {}

    def _build_field_forms(self):
        """The field's residual row and the 2 × 2 block Jacobian (`nonlocal_field`)."""
        f, V = self.field, self.V
        w, de = ufl.TestFunction(f.space), ufl.TrialFunction(f.space)
        du = ufl.TrialFunction(V)
        j_ue, j_eu, j_ee = f.blocks(self._v, du, w, de, mandel_strain)
        self._F_field = dolfinx.fem.form(f.residual(w))
        self._J_blocks = [[self.J_form, dolfinx.fem.form(j_ue)],
                          [dolfinx.fem.form(j_eu), dolfinx.fem.form(j_ee)]]
        self._n_u = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        self._be = dolfinx.fem.petsc.create_vector(self._F_field)

    # -- views of the response and the state -----------------------------------------------
    @property
    def trial_response(self) -> MergedResponse | None:
        """Merged response of the last evaluation of the current solve (None outside one)."""
        return None if self.trial is None else self.trial.merged

    @property
    def committed(self) -> MergedResponse:
        """The merged response of the last committed step (or the initial state)."""
        return self.committed_trial.merged

    @property
    def current(self) -> MergedResponse:
        """The last solved values if a solve is pending, else the committed ones."""
        return (self.trial or self.committed_trial).merged

    @property
    def state(self) -> LawState:
        """The committed state of all owned points as one `LawState` (read it, do not write)."""
        return LawState(**self.points.state_arrays())

    def _copy_state(self):
        return {k: v.copy() for k, v in self.points.state_arrays().items()}

    # -- one evaluation ----------------------------------------------------------------------
    def _unpack(self, x):
        """u (and the field) ← the unknowns' vector x, ghosts updated."""
        if self.field is None:
            x.copy(compat.petsc_vec(self.u))
        else:
            xa, n = x.array_r, self._n_u
            self.u.x.array[:n] = xa[:n]
            f = self.field.function
            f.x.array[: len(xa) - n] = xa[n:]
            f.x.scatter_forward()
        self.u.x.scatter_forward()

    def _pack(self, x):
        """The unknowns' vector x ← u (and the field): owned entries."""
        if self.field is None:
            compat.petsc_vec(self.u).copy(x)
            return
        xa, n = x.array, self._n_u
        xa[:n] = self.u.x.array[:n]
        xa[n:] = self.field.function.x.array[: len(xa) - n]

    def _constitutive(self, x):
        """u ← x, strains at the points, the laws, stress written; failures counted."""
        self._unpack(x)
        rows = np.zeros((self.rule.size, 4))
        rows[:, IN_PLANE] = self.rule.evaluate(self._strain_expr)
        ebar = None if self.field is None else self.field.at_points()
        try:
            trial = self.points.evaluate(rows, self.dt, guess=self.trial, nonlocal_value=ebar)
            failed = trial.failed
        except ParameterError:       # non-finite strain: a diverging Newton iterate
            trial, failed = None, 1
        self._failures = self.comm.allreduce(failed)
        # the tangent waits for the Jacobian: a step's last residual needs none
        if trial is not None:
            self.points.write_stress(trial, self.sigma)
            if self.field is not None:
                self.field.write_source(trial.parts, self.points.zones)
        self._tangent_pending = self.trial = trial
        self._x_seen, self._dt_seen = x.array_r.copy(), self.dt

    def _seen(self, x):
        """True on every rank when x is the iterate last evaluated (a collective decision)."""
        # the same x over the same dt from the same committed state (commit() forgets it)
        same = (self._x_seen is not None and self.dt == self._dt_seen
                and np.array_equal(self._x_seen, x.array_r))
        return bool(self.comm.allreduce(int(same), op=MPI.MIN))

    def _timed(self, key, fn, *args):
        t = time.perf_counter()
        fn(*args)
        self._times[key] = self._times.get(key, 0.0) + time.perf_counter() - t

    def _assemble_residual(self, x, b):
        if self.field is None:
            self._assemble_u_residual(x, b)
        else:
            self._assemble_block_residual(b)
        if self._failures:
            b.set(np.nan)

    def _assemble_u_residual(self, x, b):
        with b.localForm() as loc:
            loc.set(0.0)
        dolfinx.fem.petsc.assemble_vector(b, self.F_form)
        compat.apply_lifting(b, [self.J_form], [self.bcs], [x], -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(b, self.bcs, x, -1.0)

    def _assemble_block_residual(self, b):
        """[u rows; field rows] into b.  The u rows' lifting is the local one (x in u); the
        field rows need none: the unknowns already hold the Dirichlet values (`solve`)."""
        bu, be = self._bu, self._be
        self._assemble_u_residual(compat.petsc_vec(self.u), bu)
        with be.localForm() as loc:
            loc.set(0.0)
        dolfinx.fem.petsc.assemble_vector(be, self._F_field)
        # the field rows' share of moving u's Dirichlet dofs to their values (zero once there)
        compat.apply_lifting(be, [self._J_blocks[1][0]], [self.bcs], [compat.petsc_vec(self.u)],
                             -1.0)
        be.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._join(b, bu, be)

    def _assemble_jacobian(self, A):
        A.zeroEntries()
        if self.field is None:
            dolfinx.fem.petsc.assemble_matrix(A, self.J_form, self.bcs)
        else:
            dolfinx.fem.petsc.assemble_matrix_block(A, self._J_blocks, self.bcs)
        A.assemble()

    def lift_dirichlet(self, out: PETSc.Vec) -> PETSc.Vec:
        """`out` ← the response vector of the present Dirichlet values with u = 0: −K_fd g in
        the free rows, g in the Dirichlet rows (K: the Jacobian last assembled); with a
        nonlocal field also −J_ed g in the field's rows (its coupling to u's Dirichlet dofs)."""
        if self.field is None:
            return self._lift_u(out)
        be = self._be
        self._lift_u(self._bu)
        with be.localForm() as loc:
            loc.set(0.0)
        compat.apply_lifting(be, [self._J_blocks[1][0]], [self.bcs], [], 1.0)
        be.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._join(out, self._bu, be)
        return out

    def _join(self, out, bu, be):
        """out (a vector of the unknowns) ← u's rows from `bu`, the field's from `be` (owned)."""
        oa, n = out.array, self._n_u
        oa[:n] = bu.array_r
        oa[n:] = be.array_r

    def _lift_u(self, out):
        with out.localForm() as loc:
            loc.set(0.0)
        compat.apply_lifting(out, [self.J_form], [self.bcs], [], 1.0)
        out.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        compat.set_bc(out, self.bcs, None, 1.0)
        return out

    def displacement_rows(self, v: PETSc.Vec) -> PETSc.Vec:
        """A new vector of the unknowns with the displacement-space vector `v` in u's rows and
        zero in the field's (a copy of `v` without a field): a functional of u on the unknowns."""
        if self.field is None:
            return v.copy()
        out = self._b.duplicate()
        with out.localForm() as loc:
            loc.set(0.0)
        out.array[: self._n_u] = v.array_r
        return out

    def _internal_force_norm(self):
        """‖∫ σ:ε(v) dx‖ at the stress now in σ, Dirichlet rows included (the reactions)."""
        b = dolfinx.fem.petsc.assemble_vector(self._f_int_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        norm = b.norm()
        b.destroy()
        return norm

    # -- measures ------------------------------------------------------------------------------
    def point_fields(self, upd: MergedResponse | None = None) -> dict[str, np.ndarray]:
        """Per-point arrays (N,) of the current (last solved or committed) values: the laws'
        fields (granular: eps_s, eps_v, rate [1/s], mu_bar, beta, regime) and p, q [Pa]; with
        a nonlocal law also the field at the points (eps_s_nonlocal: ε̄).  This rank's Gauss
        points only: reduce over ranks (``problem.comm.allreduce(f.max(), op=MPI.MAX)``) for a
        global maximum or sum."""
        upd = upd or self.current
        p, q = p_q(upd.stress)
        out = {**upd.fields, "p": p, "q": q}
        if self.field is not None:
            out[self.field.name] = self.field.at_points()
        return out

    def cell_averages(self, names: Sequence[str] | None = None) -> dict[str, dolfinx.fem.Function]:
        """DG0 Functions (name → Function) of the cell averages of `point_fields` (`output`)."""
        fields = self.point_fields()
        return output.cell_averages({k: fields[k] for k in names or fields}, self.rule, self.mesh)

    def reaction(self, facets: np.ndarray, component: int = 1) -> float:
        """The force [N per m of thickness] along +x (component 0) or +y (1) that the support
        of `facets` (their Dirichlet dofs) exerts on the body: the residual (stress minus
        applied loads) tested with a function that is 1 on the dofs of those facets, summed
        over ranks.  Sign: along the axis, not into the body — on a top platen pressing down
        it is < 0 (reaction/width is the axial stress, tension positive), on the bottom one
        > 0.  `boundaries.force_on` gives the force into the body (> 0 in compression)."""
        require("component", component, component in (0, 1), "0 (x) or 1 (y)")
        key = (component, hash(np.asarray(facets).tobytes()))
        if key not in self._reaction_forms:
            self._reaction_forms[key] = boundary_indicator(self.V, facets, component)
        return self.virtual_work(self._reaction_forms[key])

    def virtual_work(self, w: dolfinx.fem.Function) -> float:
        """The residual tested with a virtual displacement `w` (a Function of V, non-zero only
        on Dirichlet dofs): the work of the reactions there [N·m/m per unit of w], summed over
        ranks.  E.g. w = e_r on a cavity wall gives the radial reaction force."""
        key = id(w)
        if key not in self._work_forms:
            form = dolfinx.fem.form(ufl.replace(self._residual_ufl, {self._v: w}))
            self._work_forms[key] = (w, form)
        return self.comm.allreduce(dolfinx.fem.assemble_scalar(self._work_forms[key][1]))
