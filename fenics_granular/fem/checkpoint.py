"""Checkpoint/restart of a `PlasticityProblem` at a committed step, exactly.

The committed `Update` (stress, tangent, μ̄, β, regime) is not stored: `restore` replays the
last committed return map from the state before that step, at the committed strain and Δt, so
a restarted run continues as if it had never stopped (to the local return-map tolerance).
Arrays are per rank: restore on the same mesh and partition (same rank count).
"""
import numpy as np

from ..material.errors import require

FIELDS = ("stress", "strain", "eps_s", "eps_v", "rate")


def checkpoint(problem):
    """{u, u_increment, dt, and prev_<field> for the state before the last commit}."""
    out = {"u": problem._u_committed.copy(), "dt": np.array(problem._dt_last),
           "committed_strain": problem.state.strain.copy(),
           "u_increment": (np.zeros_like(problem._u_committed) if problem._du_last is None
                           else problem._du_last.copy()),
           "has_increment": np.array(problem._du_last is not None)}
    for name in FIELDS:
        out["prev_" + name] = getattr(problem._state_prev, name).copy()
    return out


def restore(problem, arrays):
    """Set the committed displacement, state and Update from `checkpoint` arrays."""
    n = problem.rule.size
    require("checkpoint points", arrays["prev_stress"].shape[0], arrays["prev_stress"].shape[0] == n,
            f"{n} (the same mesh and rank count as when it was written)")
    require("checkpoint dofs", len(arrays["u"]), len(arrays["u"]) == len(problem._u_committed),
            f"{len(problem._u_committed)} local displacement values")
    st = problem.state
    for name in FIELDS:
        getattr(st, name)[:] = arrays["prev_" + name]
    problem._state_prev = st.copy()
    problem.points.refresh()
    dt = float(arrays["dt"])
    trial = problem.points.return_map(np.asarray(arrays["committed_strain"]), dt)
    st.commit(trial.update)
    problem.points.refresh()
    problem.committed_trial, problem.trial, problem.last_result = trial, None, None
    problem._u_committed[:] = arrays["u"]
    problem.u.x.array[:] = arrays["u"]
    problem._du_last = np.array(arrays["u_increment"]) if bool(arrays["has_increment"]) else None
    problem._dt_last = dt
    problem.points.write(trial, problem.sigma, problem.tangent, problem.apex_stiffness)
