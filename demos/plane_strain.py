"""Plane-strain shear banding (paper §4.2): `mpirun -n 2 python3 demos/plane_strain.py --out DIR`.

Same options as `python3 -m fenics_granular plane-strain` (see --help); PETSc options after `--`."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fenics_granular.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["plane-strain", *sys.argv[1:]]))
