"""The reproducible cell partition (`fem.partition`): balanced, connected parts and the right
ghost ranks on a graph we can check by hand, and the same partition on every run of the
package's meshes (PT-Scotch gave a new one on each of 8 runs of the 4 mm mesh on 3 ranks)."""
import numpy as np
import pytest

from fenics_granular.fem.partition import bisection_parts, destinations
from mpi_run import mpirun_json


def grid_graph(nx, ny):
    """CSR (offsets, neighbours) of the nx × ny grid's 4-neighbour graph, node = i + nx j."""
    nodes = np.arange(nx * ny).reshape(ny, nx)
    pairs = np.concatenate([np.stack([nodes[:, :-1].ravel(), nodes[:, 1:].ravel()], 1),
                            np.stack([nodes[:-1].ravel(), nodes[1:].ravel()], 1)])
    pairs = np.concatenate([pairs, pairs[:, ::-1]])
    pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    counts = np.bincount(pairs[:, 0], minlength=nx * ny)
    return np.concatenate([[0], np.cumsum(counts)]), pairs[:, 1]


def connected(offsets, neighbours, members):
    """True when the nodes `members` form one connected subgraph."""
    inside = np.zeros(len(offsets) - 1, bool)
    inside[members] = True
    seen, stack = {int(members[0])}, [int(members[0])]
    while stack:
        i = stack.pop()
        for j in neighbours[offsets[i]:offsets[i + 1]]:
            if inside[j] and int(j) not in seen:
                seen.add(int(j))
                stack.append(int(j))
    return len(seen) == len(members)


@pytest.mark.parametrize("nparts", [2, 3, 4, 7])
def test_bisection_gives_balanced_connected_parts_across_the_long_side(nparts):
    """A 20 × 35 grid (the sample's aspect ratio): sizes within one node of each other, the
    same parts on a second call; two parts connected and cut across the long side (more parts
    may come out in pieces: a ball cut out of a half can split its rest).  On this 4-neighbour graph the level
    sets are diagonals (graph distance is the Manhattan one): the cut has 39 edges, the short
    side 20 (on the triangles of the sample mesh the fronts are rounder: docs/benchmarks.md)."""
    offsets, neighbours = grid_graph(20, 35)
    parts = bisection_parts(offsets, neighbours, nparts)
    sizes = np.bincount(parts, minlength=nparts)
    assert sizes.max() - sizes.min() <= 1 and sizes.sum() == 700
    if nparts == 2:
        assert all(connected(offsets, neighbours, np.flatnonzero(parts == p)) for p in range(2))
        node = np.repeat(np.arange(700), np.diff(offsets))
        assert np.count_nonzero(parts[node] != parts[neighbours]) // 2 <= 2 * 20
    assert np.array_equal(parts, bisection_parts(offsets, neighbours, nparts))


def test_ghost_destinations_list_the_owner_then_the_neighbours_other_ranks():
    offsets, neighbours = grid_graph(6, 4)
    parts = bisection_parts(offsets, neighbours, 3)
    data, ptr = destinations(offsets, neighbours, parts, ghosting=True)
    for i in range(24):
        got = data[ptr[i]:ptr[i + 1]]
        others = sorted(set(parts[neighbours[offsets[i]:offsets[i + 1]]]) - {parts[i]})
        assert got.tolist() == [parts[i]] + others
    data, ptr = destinations(offsets, neighbours, parts, ghosting=False)
    assert np.array_equal(data, parts) and np.array_equal(ptr, np.arange(25))


@pytest.mark.dolfinx
@pytest.mark.parametrize("ranks", [2, 3])
def test_the_package_meshes_are_partitioned_alike_on_every_run(tmp_path, ranks):
    """Three runs of the 4 mm sample mesh on `ranks` ranks: every rank owns the same cells in
    the same order each time, and the parts are balanced (within 2 %)."""
    runs = [mpirun_json(ranks, "partition_run.py", tmp_path / f"run{k}.json") for k in range(3)]
    assert runs[0] == runs[1] == runs[2]
    sizes = [len(rank["midpoints"]) for rank in runs[0]]
    assert max(sizes) <= 1.02 * min(sizes)
