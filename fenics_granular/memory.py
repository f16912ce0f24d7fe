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


def reset_peak() -> bool:
    """Return freed heap to the system (glibc's malloc_trim) and restart the peak resident
    memory that `peak_since_reset_mb` reads (Linux's VmHWM, reset through /proc/self/clear_refs);
    False where that file cannot be written (then the peak is the process's)."""
    import ctypes

    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _status_mb(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return float(line.split()[1]) / 1024.0
    raise OSError(f"no {key} in /proc/self/status")


def resident_mb() -> float:
    """Resident memory of this process now [MB] (VmRSS)."""
    return _status_mb("VmRSS")


def peak_since_reset_mb() -> float:
    """Peak resident memory since the last `reset_peak` [MB] (VmHWM)."""
    return _status_mb("VmHWM")
