"""Checkpoint/restart of a `PlasticityProblem` at a committed step, exactly, on any partition.

The committed `Update` (stress, tangent, μ̄, β, regime) is not stored: `restore` replays the
last committed return map from the state before that step, at the committed strain and Δt, so
a restarted run continues as if it had never stopped (to the local return-map tolerance).

Why coordinates: the graph partitioner may split the same mesh differently in another run
(or another rank count), so local row orders differ.  `checkpoint` writes only owned rows,
each with its physical position (Gauss points: `point_xy`, displacement nodes: `node_xy`);
`restore` takes the rows of *all* ranks' checkpoints concatenated and picks, for every local
Gauss point and every local (owned and ghost) node, the saved row at the same position
(`match_rows`).  The Gauss points of one cell may come in another order in another partition
(its vertex order can change): matching each point by position handles that too.
"""
import numpy as np

from ..errors import ParameterError

FIELDS = ("stress", "strain", "eps_s", "eps_v", "rate")
POINT_ROWS = ("committed_strain",) + tuple("prev_" + name for name in FIELDS)    # rows per Gauss point
NODE_ROWS = ("u", "u_increment")                                                   # rows per node
RTOL = 1e-9          # position tolerance relative to the extent of the points


def _nodes(problem):
    """(node coordinates (n_local, 2) owned then ghost, number owned, block size)."""
    imap = problem.V.dofmap.index_map
    return problem.V.tabulate_dof_coordinates()[:, :2], imap.size_local, problem.V.dofmap.index_map_bs


def checkpoint(problem):
    """Owned rows of {u, u_increment (per node), committed_strain, prev_<field> (state before
    the last commit, per Gauss point)}, their positions point_xy / node_xy, dt, has_increment."""
    xy, owned, bs = _nodes(problem)
    du = np.zeros_like(problem._u_committed) if problem._du_last is None else problem._du_last
    out = {"point_xy": problem.rule.coordinates[:, :2].copy(), "node_xy": xy[:owned].copy(),
           "u": problem._u_committed.reshape(-1, bs)[:owned].copy(),
           "u_increment": du.reshape(-1, bs)[:owned].copy(),
           "committed_strain": problem.state.strain.copy(),
           "dt": np.array(problem._dt_last), "has_increment": np.array(problem._du_last is not None)}
    for name in FIELDS:
        out["prev_" + name] = getattr(problem._state_prev, name).copy()
    return out


def match_rows(saved, local, what, rtol=RTOL):
    """Index into `saved` (M, d) of the row at the position of each `local` row (N, d).

    Positions are quantised to cells of 4·tol (tol = rtol × extent of both sets) and matched by
    sort + searchsorted on the 2^d grids shifted by 0 or half a cell per axis: two positions
    within tol share a cell on at least one of them.  Raises `ParameterError` naming `what`
    unless every local row has exactly one saved row within tol."""
    saved, local = np.asarray(saved, float), np.asarray(local, float)
    found = np.full(len(local), -1)
    both = np.concatenate([saved, local])
    lo, hi = (both.min(axis=0), both.max(axis=0)) if len(both) else (0.0, 0.0)
    tol = rtol * max(float(np.max(hi - lo)), 1e-300)
    cell = 4.0 * tol
    span = np.floor((hi - lo) / cell).astype(np.int64) + 2
    d = saved.shape[1]
    for shift in np.array(np.meshgrid(*[[0.0, 0.5]] * d)).reshape(d, -1).T:
        def key(p):
            return np.ravel_multi_index(np.floor((p - lo) / cell + shift).astype(np.int64).T, span)

        ks = key(saved)
        order = np.argsort(ks, kind="stable")
        ks = ks[order]
        twins = np.count_nonzero(ks[1:] == ks[:-1])
        if twins:
            raise ParameterError(f"checkpoint: {twins} saved {what} lie within {cell:.3g} m of another "
                                 "one: the files are not the pieces of one checkpoint")
        if not len(ks):
            break
        todo = np.flatnonzero(found < 0)
        kl = key(local[todo])
        pos = np.minimum(np.searchsorted(ks, kl), len(ks) - 1)
        cand = order[pos]
        hit = (ks[pos] == kl) & (np.abs(saved[cand] - local[todo]).max(axis=1) <= tol)
        found[todo[hit]] = cand[hit]
    missing = int(np.count_nonzero(found < 0))
    if missing:
        raise ParameterError(f"checkpoint: {missing} of {len(local)} local {what} have no saved point "
                             f"within {tol:.3g} m: not the same mesh")
    return found


def restore(problem, arrays):
    """Set the committed displacement, state and Update from `checkpoint` arrays (all ranks'
    rows concatenated, in any order; scalars as written)."""
    if "point_xy" not in arrays or "node_xy" not in arrays:
        raise ParameterError("checkpoint: no point_xy / node_xy (written by an older version): start afresh")
    at_point = match_rows(arrays["point_xy"], problem.rule.coordinates[:, :2], "Gauss points")
    at_node = match_rows(arrays["node_xy"], _nodes(problem)[0], "displacement nodes")
    rows = {**{k: np.asarray(arrays[k])[at_point] for k in POINT_ROWS},
            **{k: np.asarray(arrays[k])[at_node].reshape(-1) for k in NODE_ROWS}}
    st = problem.state
    for name in FIELDS:
        getattr(st, name)[:] = rows["prev_" + name]
    problem._state_prev = st.copy()
    problem.points.refresh()
    dt = float(arrays["dt"])
    trial = problem.points.return_map(rows["committed_strain"], dt)
    st.commit(trial.update)
    problem.points.refresh()
    problem.committed_trial, problem.trial, problem.last_result = trial, None, None
    problem._u_committed[:] = rows["u"]
    problem.u.x.array[:] = rows["u"]
    problem._du_last = rows["u_increment"] if bool(arrays["has_increment"]) else None
    problem._dt_last = dt
    problem.points.write(trial, problem.sigma, problem.tangent, problem.apex_stiffness)
