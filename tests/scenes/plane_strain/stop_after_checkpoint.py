"""`python3 stop_after_checkpoint.py K ARGS…`: the plane-strain CLI with ARGS, every rank leaving
cleanly right after the checkpoint of step K, as a killed run would have left it (but at a
known step).  Used by test_plane_strain_restart.py."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from fenics_granular.cli import main  # noqa: E402
from fenics_granular.stepping import Checkpoint  # noqa: E402

STOP = int(sys.argv[1])
_save = Checkpoint.save


def save_then_stop(self, step, meta, arrays):
    _save(self, step, meta, arrays)
    if step == STOP:
        raise SystemExit(0)


if __name__ == "__main__":
    Checkpoint.save = save_then_stop
    sys.exit(main(["plane-strain", *sys.argv[2:]]))
