"""Crash-safe file writes (standard library only): every output a run rewrites goes through
`write_atomic`, every log row through `append`, so a run killed at any moment leaves each file
either as it was or complete (a log may end in a partial row, which `truncate_csv` drops).

    write_atomic(path, data)  temp file in the same folder, write, flush, fsync, os.replace
    append(path, data)        one write(2) on an O_APPEND descriptor
    remove_temporaries(dir)   leftovers of writes that a kill interrupted
    try_lock(path), locked(path)  exclusive flock of a lock file (non-blocking / blocking)

A kill cannot split one write(2) to a regular file nor a rename, so neither needs more against
kills; the fsync before the rename keeps a replaced file whole across a power cut too.  Appends
and the folder are not fsynced (~4 ms each on this machine's disk: ~1.4 s per 170-step run).
"""
from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path

TEMP_TAG = ".part-"          # temp files are named .<name>.part-<pid>


def write_atomic(path, data):
    """Replace `path` by the bytes (or text, UTF-8) `data`: readers see the old or the new file."""
    path = Path(path)
    if isinstance(data, str):
        data = data.encode("utf-8")
    tmp = path.with_name(f".{path.name}{TEMP_TAG}{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def append(path, data):
    """Append the bytes (or text) `data` to `path` in one write(2)."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    finally:
        os.close(fd)


def remove_temporaries(folder):
    """Delete the temp files that interrupted `write_atomic` calls left in `folder`."""
    for f in Path(folder).glob(f".*{TEMP_TAG}*"):
        f.unlink(missing_ok=True)


def _holder(fd):
    """Write this process's id into a lock file it holds."""
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)


def try_lock(path):
    """An open descriptor holding an exclusive flock on `path` (created; it then holds this
    process's id), or None when another process (or descriptor) holds it.  The kernel releases
    it when the process ends, even by SIGKILL; `os.close` releases it earlier."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    _holder(fd)
    return fd


@contextmanager
def locked(path):
    """Hold an exclusive flock on `path` (created) for the `with` block, waiting for it."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        _holder(fd)
        yield
    finally:
        os.close(fd)
