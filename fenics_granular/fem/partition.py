"""A reproducible cell partition: the same mesh on the same rank count gives the same ranks' cells
on every run.

Why: dolfinx distributes a mesh with PT-Scotch, and Debian's Scotch does not return the same
partition twice.  Measured (2026-12-18, dolfinx 0.5.2): the 16 mm plane-strain mesh on 2 ranks
came out with its two halves swapped between the ranks in 1 run of 8 (also with Scotch called
serially on one rank), and the 4 mm mesh on 3 or 4 ranks with a different partition in each
of 8 runs.  Another partition numbers the dofs differently, so the assembly and MUMPS's
factorisation add in another order: two 2-rank runs of one scene then part at round-off, and
past a bifurcation round-off picks the path.

How: the meshes of this package are built on one rank (`fem.mesh`), so that rank partitions
the whole dual graph by recursive bisection, deterministically: breadth-first level sets from
a pseudo-peripheral cell (the cell farthest from the subgraph's first cell), cut at the
fraction of cells the two halves' rank counts ask for, ties broken by cell number.  On these
compact 2D samples the cuts run across the long side, close to Scotch's in size.  A graph that
arrives on several ranks (a mesh read in parallel) goes to the `fallback` partitioner.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable


def bisection_parts(offsets: np.ndarray, neighbours: np.ndarray, nparts: int) -> np.ndarray:
    """The part (0 … nparts − 1) of every node of the graph in CSR form (`offsets`, `neighbours`:
    node i's neighbours are neighbours[offsets[i]:offsets[i + 1]]), by recursive bisection."""
    n = len(offsets) - 1
    parts = np.zeros(n, dtype=np.int32)
    todo = [(np.arange(n), 0, nparts)]
    while todo:
        nodes, first, count = todo.pop()
        if count == 1 or len(nodes) == 0:
            parts[nodes] = first
            continue
        order = _level_order(offsets, neighbours, nodes, n)
        low = count // 2
        cut = int(round(len(nodes) * low / count))
        todo += [(np.sort(order[:cut]), first, low),
                 (np.sort(order[cut:]), first + low, count - low)]
    return parts


def _level_order(offsets, neighbours, nodes, n):
    """`nodes` ordered by breadth-first distance from a pseudo-peripheral node of their subgraph
    (then by node number); unreachable nodes last."""
    inside = np.zeros(n, dtype=bool)
    inside[nodes] = True
    dist = _distances(offsets, neighbours, inside, nodes[0], n)
    far = nodes[np.argmax(dist[nodes])]          # the first node at the largest distance
    dist = _distances(offsets, neighbours, inside, far, n)
    key = np.where(dist[nodes] < 0, n, dist[nodes])
    return nodes[np.lexsort((nodes, key))]


def _distances(offsets, neighbours, inside, start, n):
    """Breadth-first distance from `start` within the nodes marked `inside` (−1: unreached)."""
    dist = np.full(n, -1, dtype=np.int64)
    dist[start], frontier, d = 0, np.array([start]), 0
    while frontier.size:
        counts = offsets[frontier + 1] - offsets[frontier]
        at = np.repeat(offsets[frontier] - np.cumsum(counts) + counts, counts)
        nb = neighbours[at + np.arange(counts.sum())]
        nb = np.unique(nb[inside[nb] & (dist[nb] < 0)])
        d += 1
        dist[nb] = d
        frontier = nb
    return dist


def destinations(offsets: np.ndarray, neighbours: np.ndarray, parts: np.ndarray,
                 ghosting: bool) -> tuple[np.ndarray, np.ndarray]:
    """(data, offsets) of every node's destination ranks: its own part first, then (with
    `ghosting`) the other parts of its neighbours, ascending: the cells it is a ghost on."""
    n = len(parts)
    if not ghosting:
        return parts.astype(np.int32), np.arange(n + 1, dtype=np.int32)
    node = np.repeat(np.arange(n), np.diff(offsets))
    other = parts[neighbours]
    keep = other != parts[node]
    pairs = np.unique(np.stack([node[keep], other[keep]], axis=1), axis=0)
    pairs = np.concatenate([np.stack([np.arange(n), parts], axis=1), pairs])
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 1] != parts[pairs[:, 0]], pairs[:, 0]))]
    counts = np.bincount(pairs[:, 0], minlength=n)
    return pairs[:, 1].astype(np.int32), np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)


def graph_partitioner(fallback: Callable) -> Callable:
    """A dolfinx graph partitioner (comm, nparts, graph, ghosting) → destinations: recursive
    bisection on the rank holding the whole graph, `fallback` when several ranks hold parts."""
    from mpi4py import MPI

    from dolfinx.cpp.graph import AdjacencyList_int32

    def partition(comm, nparts, graph, ghosting):
        n = graph.num_nodes
        if comm.allreduce(int(n > 0), op=MPI.SUM) > 1:
            return fallback(comm, nparts, graph, ghosting)
        offsets = np.asarray(graph.offsets, dtype=np.int64)
        neighbours = np.asarray(graph.array, dtype=np.int64)   # global = local: one holder
        parts = bisection_parts(offsets, neighbours, nparts) if n else np.zeros(0, np.int32)
        return AdjacencyList_int32(*destinations(offsets, neighbours, parts, ghosting))

    return partition
