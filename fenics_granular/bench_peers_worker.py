"""One side of `bench peers` under mpirun: writes one JSON record of the run (rank 0).

    mpirun -n R python3 -m fenics_granular.bench_peers_worker peer SCRIPT OUT.json
    mpirun -n R python3 -m fenics_granular.bench_peers_worker ours|collapse H OUT.json

peer: runs the user's script (a scratch copy prepared by `bench_peers`) as `__main__`, its code
untouched; the split of its Newton loop is timed from outside, by wrapping the dolfinx calls it
makes (`fem.Expression` creation and `eval`: constitutive update; `fem.petsc.assemble_vector`,
`assemble_matrix_mat`, `apply_lifting`, `set_bc`: assembly) and by PETSc's event log (the
linear solve).  Its loop runs from its first assembly to its last wrapped call.
ours: `studies.peers.pressure_ramp` on the same mesh, split by `StepResult.times` and the same
event log.  collapse: `studies.peers.collapse`, the perfectly plastic plateau (untimed).
"""
from __future__ import annotations

import functools
import json
import sys
import time

# the direct solve's two halves (PCSetUp is called outside KSPSolve's event under SNES)
EVENTS = {"PCSetUp": "factorisation", "PCApply": "triangular solve"}
ASSEMBLY = ("assemble_vector", "assemble_matrix_mat", "apply_lifting", "set_bc")


class PetscEvents:
    """Seconds spent in `EVENTS` on this rank since construction."""

    def __init__(self):
        from petsc4py import PETSc

        PETSc.Log.begin()
        self._events = {k: PETSc.Log.Event(k) for k in EVENTS}
        self._start = self._read()

    def _read(self):
        return {k: e.getPerfInfo()["time"] for k, e in self._events.items()}

    def since(self):
        now = self._read()
        return {label: now[k] - self._start[k] for k, label in EVENTS.items()}


class CallTimer:
    """Wraps library functions and sums their wall time per category (outermost calls only:
    a wrapped call inside another is not counted twice); notes the first and last call."""

    def __init__(self):
        self.totals, self.first, self.last, self._depth = {}, None, None, 0

    def wrap(self, owner, name, category):
        fn = getattr(owner, name)

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            self._depth += 1
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self._depth -= 1
                t1 = time.perf_counter()
                if self._depth == 0:
                    self.totals[category] = self.totals.get(category, 0.0) + t1 - t0
                    self.last = t1
                if self.first is None and category == "assembly":
                    self.first = t0
        setattr(owner, name, timed)


def _peer(script, comm):
    import runpy
    import warnings

    import matplotlib

    matplotlib.use("Agg")                   # the peer's plt.show() draws nothing
    import dolfinx.fem
    import dolfinx.fem.petsc

    timer = CallTimer()
    timer.wrap(dolfinx.fem.Expression, "__init__", "constitutive")
    timer.wrap(dolfinx.fem.Expression, "eval", "constitutive")
    for name in ASSEMBLY:
        timer.wrap(dolfinx.fem.petsc, name, "assembly")
    events = PetscEvents()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = runpy.run_path(script, run_name="__main__")
    results = g["results"][1:]
    owner = comm.allgather(len(g["bottom_inside_dof"]) > 0).index(True)
    results = comm.bcast(results, root=owner)
    V = g["V"]
    return {"t": [float(v) for v in results[:, 1]], "u": [float(v) for v in results[:, 0]],
            "iterations": [int(v) for v in results[:, 2]],
            "dofs": V.dofmap.index_map.size_global * V.dofmap.index_map_bs,
            "wall": timer.last - timer.first, "times": timer.totals, "events": events.since()}


def _ours(h, comm):
    from .studies import peers

    mesh, facets = peers.cylinder_mesh(h, comm)
    events = PetscEvents()
    out = peers.pressure_ramp(mesh, facets)
    out["events"] = events.since()
    out["times"] = {k: out["times"][k] for k in ("constitutive", "assembly")}
    return out


def _collapse(h, comm):
    from .studies import peers

    c = peers.collapse(*peers.cylinder_mesh(h, comm))
    return {"plateau_over_qlim": c["plateau"] / peers.q_lim(), "error": c["error"],
            "steps": c["steps"]}


def _memory(comm):
    from .memory import peak_memory_per_rank

    return peak_memory_per_rank(comm)


def _max_over_ranks(comm, record):
    """Times as the maximum over ranks (the slowest rank sets the pace)."""
    from mpi4py import MPI

    record["wall"] = comm.allreduce(record["wall"], op=MPI.MAX)
    for key in ("times", "events"):
        record[key] = {k: comm.allreduce(v, op=MPI.MAX) for k, v in sorted(record[key].items())}
    return record


def main(argv):
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    side, arg, out = argv
    if side == "collapse":
        record = _collapse(float(arg), comm)
    else:
        record = _peer(arg, comm) if side == "peer" else _ours(float(arg), comm)
        record = _max_over_ranks(comm, record)
    memory = _memory(comm)
    if comm.rank == 0:
        record["memory"] = memory
        record["ranks"] = comm.size
        with open(out, "w", encoding="utf-8") as f:
            json.dump(record, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
