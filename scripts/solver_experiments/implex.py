"""The plane-strain scene with IMPL-EX integration (`material.Implex`) instead of backward
Euler inside the Newton loop.

The question: does a positive-definite, regime-frozen stress inside each step (Newton never
meets the softening tangent nor the cone/apex switch) buy the band phase without cut-backs,
and at what error against the default?  Patches the scene's materials (every zone's law is
wrapped; the acoustic analysis reads the implicit tangent through `Law.material_tangent`).
The other arguments go to `plane-strain` unchanged, e.g.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/implex.py --scene plane_strain_to4pct \\
        --steps 320 --out OUT_DIR --quiet
"""
import sys

from fenics_granular.cli import main
from fenics_granular.material import Implex
from fenics_granular.scenes.plane_strain.setup import PlaneStrainSetup

solved = PlaneStrainSetup.solved_materials


def implex_materials(self):
    return tuple(None if m is None else Implex(m.law) for m in solved(self))


if __name__ == "__main__":
    PlaneStrainSetup.solved_materials = implex_materials
    sys.exit(main(["plane-strain", *sys.argv[1:]]))
