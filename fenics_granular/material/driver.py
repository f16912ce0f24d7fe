"""Homogeneous material-point paths of any `Law` under mixed stress/strain control.

Axial direction is y (Mandel index 1), compression negative.  Each step prescribes the axial
strain and the zero strain components, and solves the stress-controlled components (the
lateral stresses) by a small Newton on the consistent tangent's free–free block, every
evaluation through `law.evaluate` (so a law of your own can be checked at a point).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError, require, require_positive
from .tensors import SQRT23, deviator, norm, p_q, principal

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    import numpy.typing as npt

    from .law import Law, LawState, Response


class DriverError(RuntimeError):
    """The mixed-control Newton of a homogeneous path did not converge."""


def mixed_control(law: Law, state: LawState, strain0: npt.ArrayLike,
                  axial_strains: Iterable[float], dt: float, free: Sequence[int],
                  target: npt.ArrayLike, *, tol: float = 1e-10,
                  maxiter: int = 40) -> tuple[list[Response], np.ndarray]:
    """Drive one point of `law` from `state` (committed in place, step by step) through the
    given axial strains (compression negative, index 1).

    `free` are the Mandel indices whose stress is held at `target` [Pa]; every other component
    but the axial one keeps its strain from `strain0`.  Returns the list of accepted responses
    and the global Newton iteration counts (evaluations, backtracking included)."""
    strain = np.array(strain0, dtype=float).reshape(1, -1)
    free = np.asarray(free)
    target = np.asarray(target, dtype=float)
    scale = max(np.abs(target).max(), np.abs(state.stress).max(), 1.0)
    updates, its = [], []
    last = np.zeros(len(free))
    for step, eps_a in enumerate(axial_strains, start=1):
        strain[0, 1] = eps_a
        start = strain[0, free].copy()
        strain[0, free] += last  # predictor: repeat the last step's lateral increment
        upd, k, worst = _solve_free(law, state, strain, dt, free, target, tol * scale, maxiter,
                                    start)
        if upd is None:
            raise DriverError(f"step {step} (axial strain {eps_a:.4g}): {k}")
        last = strain[0, free] - start
        state.commit(upd)
        # report the hardest local solve of the step (its first global iteration, typically)
        upd.iterations, upd.residuals = worst.iterations, worst.residuals
        upd.tangent = None  # a history needs no tangents; release them (or their lazy builders)
        updates.append(upd)
        its.append(k)
    return updates, np.array(its)


def _harder(upd, worst):
    """Whether the local solve of `upd` took more iterations than that of `worst`."""
    if worst is None:
        return True
    return upd.iterations is not None and upd.iterations.max() > worst.iterations.max()


def _solve_free(law, state, strain, dt, free, target, atol, maxiter, fallback):
    """Newton on the free strain components with backtracking: an iterate whose residual grew,
    or whose free-free tangent is singular (e.g. at the apex of the cone), is pulled half-way
    back to the last good one — with stiff elasticity a predictor error of 1e-6 is already
    tens of kPa.  The last good response warm-starts the law (`guess`).  Returns
    (response, iterations, hardest response) or (None, message, None)."""
    good, good_norm = fallback.copy(), np.inf
    guess, worst = None, None
    elastic = abs(np.linalg.det(law.elastic_tangent(strain.shape[1])[np.ix_(free, free)]))
    for k in range(1, maxiter + 1):
        upd = law.evaluate(strain.copy(), state, dt, guess)
        if not upd.ok:
            return None, "the local return map did not converge", None
        if _harder(upd, worst):
            worst = upd
        res = upd.stress[0, free] - target
        norm = np.abs(res).max()
        if norm <= atol:
            return upd, k, worst
        jac = upd.tangent[0][np.ix_(free, free)]
        singular = abs(np.linalg.det(jac)) <= 1e-12 * elastic   # relative to elasticity's
        if singular or norm > good_norm:
            if np.abs(strain[0, free] - good).max() <= 1e-15 * max(np.abs(good).max(), 1e-3):
                break
            strain[0, free] = 0.5 * (strain[0, free] + good)
            continue
        good, good_norm = strain[0, free].copy(), norm
        guess = upd
        strain[0, free] -= np.linalg.solve(jac, res)
    if singular:
        return None, (f"the point is at the apex (zero tangent) and cannot carry the prescribed "
                      f"stress {target.tolist()} Pa: a cohesionless cone has no strength without "
                      f"confinement"), None
    return None, f"mixed-control Newton did not converge (residual {good_norm:.3g} Pa)", None


def _history(updates, its, time, axial):
    """The path's columns: strains, stress invariants, then every history and extra array of
    the law's responses by name, the local iterations (if the law reports them)."""
    stress = np.array([u.stress[0] for u in updates])
    strain = np.array([u.strain[0] for u in updates])
    p, q = p_q(stress)
    sig = principal(stress)
    out = {
        "time": time,
        "axial_strain": -axial,  # compression reported positive
        "shear_strain": SQRT23 * norm(deviator(strain)),
        "volumetric_strain": strain[:, :3].sum(axis=1),
        "p": p,
        "q": q,
        "stress_ratio": np.divide(-q, p, out=np.zeros_like(q), where=p != 0),
        "sigma1_sigma3": np.divide(sig[:, 0], sig[:, -1], out=np.ones_like(q),
                                   where=sig[:, -1] != 0),
    }
    first = updates[0] if updates else None
    for name in () if first is None else (*first.history, *first.extra):
        out.setdefault(name, np.array([getattr(u, name)[0] for u in updates]))
    if first is not None and first.iterations is not None:
        out["local_iterations"] = np.array([u.iterations[0] for u in updates])
    out.update({"global_iterations": its, "stress": stress, "strain": strain,
                "local_residuals": [u.residuals for u in updates]})
    return out


def _axial_schedule(axial_rate, axial_strain, n_steps):
    require_positive("axial_rate", axial_rate)
    require_positive("axial_strain", axial_strain)
    require("n_steps", n_steps, int(n_steps) == n_steps and n_steps >= 1, "an integer >= 1")
    dt = axial_strain / axial_rate / n_steps
    time = dt * np.arange(1, n_steps + 1)
    return dt, time, -axial_rate * time


def triaxial(law: Law, *, confining: float = 25e3, axial_rate: float = 0.002,
             axial_strain: float = 0.5,
             n_steps: int = 1000) -> dict[str, np.ndarray | list[list[float]]]:
    """Triaxial compression of `law` (6-component rows): isotropic consolidation to
    −`confining` [Pa], then the axial strain rises at `axial_rate` [1/s] to `axial_strain`
    while the lateral stresses stay."""
    require_positive("confining", confining)
    dt, time, axial = _axial_schedule(axial_rate, axial_strain, n_steps)
    s0 = np.array([-confining] * 3 + [0.0] * 3)
    state = law.initial_state(1, 6, stress=s0)
    updates, its = mixed_control(law, state, np.zeros(6), axial, dt, [0, 2], [-confining] * 2)
    return _history(updates, its, time, axial)


def plane_strain(law: Law, *, sigma_lateral: float = -105e3, sigma_axial0: float = -210e3,
                 sigma_out0: float | None = None, axial_rate: float = 0.085,
                 axial_strain: float = 0.085,
                 n_steps: int = 200) -> dict[str, np.ndarray | list[list[float]]]:
    """Plane-strain compression of `law` (εzz = 0, 4-component rows) from the consolidated
    state σxx = `sigma_lateral`, σyy = `sigma_axial0`, σzz = `sigma_out0` [Pa] (default:
    `sigma_lateral`), held lateral stress, axial strain at `axial_rate` [1/s] to
    `axial_strain`."""
    for name, v in (("sigma_lateral", sigma_lateral), ("sigma_axial0", sigma_axial0)):
        require(name, v, np.isfinite(v) and v < 0, "< 0 (compression, Pa)")
    sigma_out0 = sigma_lateral if sigma_out0 is None else sigma_out0
    dt, time, axial = _axial_schedule(axial_rate, axial_strain, n_steps)
    stress0 = np.array([sigma_lateral, sigma_axial0, sigma_out0, 0.0])
    state = law.initial_state(1, 4, stress=stress0)
    updates, its = mixed_control(law, state, np.zeros(4), axial, dt, [0], [sigma_lateral])
    return _history(updates, its, time, axial)


__all__ = ["DriverError", "ParameterError", "mixed_control", "plane_strain", "triaxial"]
