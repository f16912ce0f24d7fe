"""The plane-strain scene with IMPL-EX integration (`implex_law.Implex`) instead of backward
Euler inside the Newton loop.

The question: does a positive-definite, regime-frozen stress inside each step (Newton never
meets the softening tangent nor the cone/apex switch) buy the band phase without cut-backs,
and at what error against the default?  Patches the scene's materials (every zone's law is
wrapped) and the merged tangent the acoustic analysis reads (the implicit one).  The other
arguments go to `plane-strain` unchanged, e.g.

    PYTHONPATH=. mpirun -n 2 python3 scripts/solver_experiments/implex.py --scene plane_strain_to4pct \\
        --steps 320 --out OUT_DIR --quiet
"""
import sys

from fenics_granular.cli import main
from fenics_granular.fem import constitutive
from fenics_granular.scenes.plane_strain.setup import PlaneStrainSetup

from implex_law import Implex

solved = PlaneStrainSetup.solved_materials


def implex_materials(self):
    return tuple(None if m is None else Implex(m.law) for m in solved(self))


def material_tangent(self):
    """Merged.tangent from each law's material tangent (Implex: the implicit one)."""
    if self._tangent is None:
        zones = self._points.zones
        parts = [{"t": getattr(z.law, "material_tangent", lambda p: p.tangent)(p)}
                 for z, p in zip(zones, self._parts)]
        self._tangent = constitutive.merge(parts, [z.idx for z in zones], self._points.rule.size)["t"]
    return self._tangent


PlaneStrainSetup.solved_materials = implex_materials
constitutive.Merged.tangent = property(material_tangent)
sys.exit(main(["plane-strain", *sys.argv[1:]]))
