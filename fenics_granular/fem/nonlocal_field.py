"""A nodal field coupled to the laws at the Gauss points: the internal length's ε̄.

`PlasticityProblem` solves for this field beside the displacement when its laws are nonlocal
(they have `nonlocal_variable`, e.g. `material.gradient.GradientLaw`): one monolithic Newton
on [u, ε̄] with the block Jacobian

    | ∫ ε(v)·T ε(δu)          ∫ ε(v)·(∂σ/∂ε̄) δε̄                         |
    | −c ∫ w (∂s/∂ε)·ε(δu)     c ∫ (w δε̄ + ℓ² ∇w·∇δε̄ − w (∂s/∂ε̄) δε̄)   |

for the residuals  ∫ σ:ε(v) − f  and  c ∫ (ε̄ w + ℓ² ∇ε̄·∇w − s w)  (s = the laws' local
variable at the points, εs; zero normal flux of ε̄ on the whole boundary, the natural
condition).  The four Gauss-point arrays (s and its three derivatives) come from the laws'
responses (`Response.coupling`).  c = scale (default: the elastic C₁₁ of the laws over ℓ) puts
the field's rows in units of force, so that one stopping test and one factorisation serve both.

A user with a coupled field of their own (another regularisation, a diffusion) subclasses
this class and overrides `field_residual` (its Jacobian follows by UFL's derivative); the
coupling through the laws stays as it is.  Degree 1 by default: ε̄ is a smoothed plastic
strain, one order below u.
"""
from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
import ufl
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem

from ..errors import ParameterError, ResolutionWarning, require
from . import compat
from .constitutive import as_law

if TYPE_CHECKING:
    from .quadrature import QuadratureRule


class NonlocalField:
    """ε̄ [-] on continuous Lagrange elements of `degree` over the mesh of `rule`, with the
    internal length `length` [m] and the row scale `scale` [N/m per unit strain and m²]."""

    def __init__(self, rule: QuadratureRule, length: float, scale: float, degree: int = 1,
                 name: str = "eps_s_nonlocal") -> None:
        require("length", length, np.isfinite(length) and length > 0, "a finite number > 0 (m)")
        require("nonlocal degree", degree, degree in (1, 2), "1 or 2")
        self.rule, self.length, self.scale, self.name = rule, float(length), float(scale), name
        self.space = compat.lagrange_space(rule.mesh, degree)
        self.function = dolfinx.fem.Function(self.space, name=name)
        self.source = rule.function(1, "source")
        self.d_source_d_strain = rule.function(3, "d_source_d_strain")
        self.d_stress_d_field = rule.function(3, "d_stress_d_field")
        self.d_source_d_field = rule.function(1, "d_source_d_field")
        self._at_points = rule.compile(self.function)
        self.committed = self.function.x.array.copy()
        self.increment = None
        check_resolution(rule, self.length)

    # -- forms -----------------------------------------------------------------------------
    def field_residual(self, w: ufl.Argument) -> ufl.Form:
        """The field's own residual tested with w, without the source: c ∫ ε̄ w + ℓ²∇ε̄·∇w."""
        e, dx = self.function, self.rule.dx
        return self.scale * (e * w + self.length ** 2 * ufl.inner(ufl.grad(e), ufl.grad(w))) * dx

    def field_jacobian(self, w: ufl.Argument, de: ufl.Argument) -> ufl.Form:
        """d(field_residual)/dε̄ in direction de (UFL's derivative: a subclass that changes the
        field equation overrides `field_residual` alone)."""
        return ufl.derivative(self.field_residual(w), self.function, de)

    def residual(self, w: ufl.Argument) -> ufl.Form:
        """The field's row of the residual: `field_residual` − c ∫ s w."""
        return self.field_residual(w) - self.scale * self.source * w * self.rule.dx

    def blocks(self, v: ufl.Argument, du: ufl.Argument, w: ufl.Argument, de: ufl.Argument,
               strain: callable) -> tuple[ufl.Form, ufl.Form, ufl.Form]:
        """The Jacobian blocks (u-row × ε̄, ε̄-row × u, ε̄-row × ε̄); `strain` maps a displacement
        to its in-plane Mandel strain (the one the laws see)."""
        dx, c = self.rule.dx, self.scale
        j_ue = ufl.inner(self.d_stress_d_field, strain(v)) * de * dx
        j_eu = -c * ufl.inner(self.d_source_d_strain, strain(du)) * w * dx
        j_ee = self.field_jacobian(w, de) - c * self.d_source_d_field * de * w * dx
        return j_ue, j_eu, j_ee

    # -- values ----------------------------------------------------------------------------
    def at_points(self) -> np.ndarray:
        """ε̄ at the owned Gauss points (N,)."""
        return self.rule.evaluate(self._at_points)[:, 0]

    def write(self, parts, zones, in_plane) -> None:
        """The laws' coupling arrays (the `coupling` dict of each zone's response) into the
        quadrature functions, ghosts updated; `in_plane`: the Mandel rows the forms see."""
        n = self.rule.size
        targets = (self.d_source_d_strain, self.d_stress_d_field, self.d_source_d_field)
        views = [f.x.array[: k * n].reshape(n, k) for f, k in zip(targets, (3, 3, 1))]
        for part, zone in zip(parts, zones):
            c, sel = part.coupling, slice(None) if zone.idx is None else zone.idx
            views[0][sel] = c["d_source_d_strain"][:, in_plane]
            views[1][sel] = c["d_stress_d_nonlocal"][:, in_plane]
            views[2][sel, 0] = c["d_source_d_nonlocal"]
        for f in targets:
            f.x.scatter_forward()

    def write_source(self, parts, zones) -> None:
        """The laws' local variable (the history their `nonlocal_variable` names) into `source`."""
        n = self.rule.size
        s = self.source.x.array[:n]
        for part, zone in zip(parts, zones):
            sel = slice(None) if zone.idx is None else zone.idx
            s[sel] = getattr(part, zone.law.nonlocal_variable)
        self.source.x.scatter_forward()

    # -- the step ----------------------------------------------------------------------------
    def start(self) -> None:
        """Back to the committed values."""
        self.function.x.array[:] = self.committed

    def extrapolate(self, s: float) -> None:
        """Add s times the last committed increment (the displacement's predictor, mirrored)."""
        if self.increment is not None:
            self.function.x.array[:] += s * self.increment

    def commit(self) -> None:
        """Take the solved field as committed and remember its increment (for the predictor)."""
        self.increment = self.function.x.array - self.committed
        self.committed[:] = self.function.x.array

    def arrays(self) -> dict[str, np.ndarray]:
        """The committed values and increment, local dofs (owned then ghost)."""
        inc = np.zeros_like(self.committed) if self.increment is None else self.increment
        return {"field": self.committed.copy(), "field_increment": inc.copy()}

    def load_arrays(self, arrays, has_increment: bool) -> None:
        """Restore what `arrays` returned (the increment only when `has_increment`)."""
        self.committed[:] = arrays["field"]
        self.function.x.array[:] = self.committed
        self.increment = np.array(arrays["field_increment"], dtype=float) if has_increment else None


# longest edge <= RESOLVES ℓ.  A gmsh mesh of nominal size h has longest edges of ~1.5 h, so
# this is h <~ ℓ: the plane-strain band (~10 ℓ wide) then spans ~10 cells, and at ℓ = 1.2 mm
# the nominal 1 mm mesh (longest edge 1.53 mm) gives the 0.5 mm mesh's curve to 0.5 %
# (docs/internal_length.md); the 2 mm one (longest ~3 mm) is 2 % off in the drop: warned.
RESOLVES = 1.5


def check_resolution(rule: QuadratureRule, length: float) -> float:
    """Warn (`ResolutionWarning`) when the largest cell diameter h (its longest edge) exceeds
    RESOLVES·ℓ; returns h [m]."""
    sizes = compat.cell_diameters(rule.mesh, rule.cells)
    h = rule.mesh.comm.allreduce(float(sizes.max()) if len(sizes) else 0.0, op=MPI.MAX)
    if h > RESOLVES * length and rule.mesh.comm.rank == 0:       # once, not once per rank
        warnings.warn(f"longest cell edge h = {1e3 * h:.3g} mm does not resolve the internal "
                      f"length length = {1e3 * length:.3g} mm (expected h <= {RESOLVES:g} x "
                      "length, i.e. a gmsh mesh size <= length: its longest edges are ~1.5 x "
                      "its mesh size; a band then spans several cells, coarser it is as narrow "
                      "as the mesh allows)",
                      ResolutionWarning, stacklevel=6)   # the PlasticityProblem(...) line
    return h


def nonlocal_field(laws, rule: QuadratureRule, degree: int = 1) -> NonlocalField | None:
    """The field of a problem whose laws (or Materials) are nonlocal, None if none is: every
    law must then be, with one internal length."""
    laws = [as_law(law) for law in laws]
    nonlocal_ = [law for law in laws if hasattr(law, "nonlocal_variable")]
    if not nonlocal_:
        return None
    if len(nonlocal_) < len(laws):
        raise ParameterError("zones: a local law beside a nonlocal one is not allowed; "
                             "expected every law nonlocal (e.g. material.gradient.GradientLaw)")
    lengths = {law.length for law in nonlocal_}
    if len(lengths) > 1:
        raise ParameterError(f"length = {sorted(lengths)} is not allowed; expected one internal "
                             "length for all laws of a problem")
    length = lengths.pop()
    C = nonlocal_[0].elastic_tangent(4)
    return NonlocalField(rule, length, C[0, 0] / length, degree)


def padded_modes(modes: PETSc.NullSpace, template: PETSc.Vec,
                 field_constant: bool = False) -> PETSc.NullSpace:
    """The displacement's near-null space (rigid-body modes) extended by zero on the field's
    rows of the block vector `template` (for algebraic multigrid on the block matrix); with
    `field_constant` also the constant field (zero on u's rows, unit norm)."""
    vecs = []
    for m in modes.getVecs():
        v = template.duplicate()
        v.set(0.0)
        n = m.getLocalSize()
        v.array[:n] = m.array_r
        vecs.append(v)
    if field_constant:
        v = template.duplicate()
        v.set(0.0)
        v.array[n:] = 1.0
        v.normalize()
        vecs.append(v)
    return PETSc.NullSpace().create(vectors=vecs, comm=template.getComm())
