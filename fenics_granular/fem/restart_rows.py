"""Checkpoint rows of a committed step keyed by position, and their restore on any partition.

A problem's step arrays (`PlasticityProblem.step_arrays`) are in this rank's local order;
`checkpoint(arrays, coords)` keeps the owned rows and tags them with their physical positions,
`restore_rows(arrays, coords)` picks, from the rows of *all* ranks' checkpoints concatenated,
the ones of this partition's local rows — which the problem then loads (`load_step`).  Both
take the positions (`RowPositions`) and arrays only: no problem.

The committed `Response` (stress, tangent, μ̄, β, regime) is not stored: `load_step` replays
the last committed law evaluation from the state before that step, at the committed strain and
Δt, so a restarted run continues as if it had never stopped (to the local return-map tolerance).

Why coordinates: the graph partitioner may split the same mesh differently in another run
(or another rank count), so local row orders differ.  `checkpoint` writes only owned rows,
each with its physical position (Gauss points: `point_xy`, displacement nodes: `node_xy`);
`restore_rows` picks, for every local Gauss point and every local (owned and ghost) node, the
saved row at the same position (`match_rows`).  The Gauss points of one cell may come in
another order in another partition (its vertex order can change): matching each point by
position handles that too.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:
    import numpy.typing as npt

RTOL = 1e-9          # position tolerance relative to the extent of the points


@dataclass(frozen=True)
class RowPositions:
    """Where the local rows of a problem's step arrays are: points (N, 2) the Gauss points;
    nodes (n_local, 2) the displacement nodes, owned then ghost, `nodes_owned` of them owned,
    `block_size` dofs each; field_nodes / field_owned the same for the nonlocal field's nodes
    (None / 0: a local problem)."""

    points: np.ndarray
    nodes: np.ndarray
    nodes_owned: int
    block_size: int
    field_nodes: np.ndarray | None = None
    field_owned: int = 0


def _is_node_row(name):
    return name in ("u", "u_increment") or name.startswith("load_")


def _is_field_row(name):
    return name in ("field", "field_increment")


def row_groups(arrays: Mapping[str, npt.ArrayLike]) -> dict[str, list[str]]:
    """{position key: names of its rows} of checkpoint arrays: "node_xy" — per displacement
    node (u, its increment, the loads' data), "field_xy" — per node of the nonlocal field (its
    value and increment), "point_xy" — per Gauss point (state, strain)."""
    keys = ("node_xy", "point_xy", "field_xy")
    rows = [k for k, v in arrays.items() if np.ndim(v) > 0 and k not in keys]
    groups = {"node_xy": [k for k in rows if _is_node_row(k)],
              "point_xy": [k for k in rows if not (_is_node_row(k) or _is_field_row(k))]}
    if "field_xy" in arrays:
        groups["field_xy"] = [k for k in rows if _is_field_row(k)]
    return groups


def checkpoint(arrays: Mapping[str, npt.ArrayLike], coords: RowPositions
               ) -> dict[str, np.ndarray]:
    """Owned rows of the step `arrays` (`PlasticityProblem.step_arrays`) with their positions
    node_xy / point_xy (/ field_xy) from `coords` (see `row_groups`), and its scalars (dt,
    has_increment)."""
    owned, bs = coords.nodes_owned, coords.block_size
    out = {"point_xy": coords.points.copy(), "node_xy": coords.nodes[:owned].copy()}
    if coords.field_nodes is not None:
        out["field_xy"] = coords.field_nodes[: coords.field_owned].copy()
    for k, v in arrays.items():
        v = np.asarray(v)
        if _is_node_row(k):
            v = v.reshape(-1, bs)[:owned]
        elif _is_field_row(k):
            v = v[: coords.field_owned]
        out[k] = v.copy()
    return out


def match_rows(saved: npt.ArrayLike, local: npt.ArrayLike, what: str, rtol: float = RTOL
               ) -> np.ndarray:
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
            raise ParameterError(f"checkpoint: {twins} saved {what} lie within {cell:.3g} m of "
                                 "another one: the files are not the pieces of one checkpoint")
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
        raise ParameterError(f"checkpoint: {missing} of {len(local)} local {what} have no saved "
                             f"point within {tol:.3g} m: not the same mesh")
    return found


def restore_rows(arrays: Mapping[str, npt.ArrayLike], coords: RowPositions
                 ) -> dict[str, np.ndarray]:
    """The rows of `checkpoint` arrays (all ranks' rows concatenated, in any order; scalars as
    written) matched by position to the local rows at `coords`: the step arrays of this
    partition, for `PlasticityProblem.load_step`."""
    if "point_xy" not in arrays or "node_xy" not in arrays or "load_g" not in arrays:
        raise ParameterError("checkpoint: no point_xy / node_xy / load_g (written by an older "
                             "version): start afresh")
    at = {"point_xy": match_rows(arrays["point_xy"], coords.points, "Gauss points"),
          "node_xy": match_rows(arrays["node_xy"], coords.nodes, "displacement nodes")}
    field = coords.field_nodes
    if (field is None) != ("field_xy" not in arrays):
        without = "out" if field is not None else ""
        raise ParameterError(f"checkpoint: written by a problem with{without} a nonlocal field; "
                             "expected the same model as the run")
    if field is not None:
        at["field_xy"] = match_rows(arrays["field_xy"], field, "nonlocal field nodes")
    rows = {k: np.asarray(v) for k, v in arrays.items() if np.ndim(v) == 0}
    for where, names in row_groups(arrays).items():
        for k in names:
            rows[k] = np.asarray(arrays[k])[at[where]]
    for k in row_groups(arrays)["node_xy"]:
        rows[k] = rows[k].reshape(-1)
        if k.startswith("load_"):          # PETSc vectors hold the owned dofs only
            rows[k] = rows[k][: coords.nodes_owned * coords.block_size]
    return rows
