"""Peak resident memory of this process and of every rank (Linux's ru_maxrss, in kB there)."""
from __future__ import annotations

import resource
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mpi4py import MPI


def peak_memory_mb() -> float:
    """Peak resident memory of this process [MB]."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def peak_memory_per_rank(comm: MPI.Comm) -> list[float] | None:
    """[MB] of every rank of `comm`, in rank order, on rank 0 (None elsewhere); collective."""
    return comm.gather(peak_memory_mb(), root=0)
