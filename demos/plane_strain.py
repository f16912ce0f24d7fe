"""Plane-strain shear banding (paper §4.2):
`PYTHONPATH=. mpirun -n 2 python3 demos/plane_strain.py --out DIR` from the repository's root
(`make demo` sets the path; none is needed after `pip install .`).

Same options as `python3 -m fenics_granular plane-strain` (see --help); PETSc options after `--`."""
import sys

from fenics_granular.cli import main

if __name__ == "__main__":
    sys.exit(main(["plane-strain", *sys.argv[1:]]))
