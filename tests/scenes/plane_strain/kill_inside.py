"""`python3 kill_inside.py [append:|atomic:]PATTERN N RANK ARGS…`: the plane-strain CLI with
ARGS, SIGKILLed by itself in the middle of its N-th write (of that kind, else of any kind) of a
file whose name matches PATTERN (fnmatch) on MPI rank RANK ("any": every rank) — half of the
bytes written, as a kill at that moment leaves them: `files.append` half a row into the file
itself, `files.write_atomic` half a temp file that is never renamed.  Used by the plane-strain
restart tests."""
import fnmatch
import os
import signal
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from fenics_granular import files  # noqa: E402
from fenics_granular.cli import main  # noqa: E402

KIND, _, PATTERN = sys.argv[1].rpartition(":")
NTH, RANK = int(sys.argv[2]), sys.argv[3]
MY_RANK = os.environ.get("OMPI_COMM_WORLD_RANK", "0")
seen = [0]


def _due(path, kind):
    if RANK not in ("any", MY_RANK) or KIND not in ("", kind) or not fnmatch.fnmatch(Path(path).name, PATTERN):
        return False
    seen[0] += 1
    return seen[0] == NTH


def _half(data):
    data = data.encode("utf-8") if isinstance(data, str) else data
    return data[: len(data) // 2]


def _die():
    sys.stdout.flush()
    os.kill(os.getpid(), signal.SIGKILL)


def write_atomic(path, data, _real=files.write_atomic):
    if _due(path, "atomic"):
        path = Path(path)
        (path.parent / f".{path.name}{files.TEMP_TAG}{os.getpid()}").write_bytes(_half(data))
        _die()
    return _real(path, data)


def append(path, data, _real=files.append):
    if _due(path, "append"):
        _real(path, _half(data))
        _die()
    return _real(path, data)


if __name__ == "__main__":
    files.write_atomic, files.append = write_atomic, append
    sys.exit(main(["plane-strain", *sys.argv[4:]]))
