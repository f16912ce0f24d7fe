"""Dump the shear-rate cell field at the acoustic onset step of the plane-strain scene and stop.

Writes OUT.npz (xy, area, rate, nucleus, inner, outer, h, the acoustic prediction and the
nucleating-band rays the run measured by both readings) on rank 0, then ends the run: the
onset comes early, so even a 1 mm mesh is quick.  Read them with onset_ridge.py, draw them with
onset_figure.py.

    SCENE=plane_strain_diamond PYTHONPATH=. mpirun -n 2 \\
        python3 scripts/band_experiments/onset_field.py MESH_MM OUT [MODEL]

SCENE: a packaged scene name or a TOML path (default plane_strain); MESH_MM 0 = the scene's mesh.
"""
import os
import sys

import numpy as np

from fenics_granular.analysis import band as band_analysis
from fenics_granular.cli import main
from fenics_granular.scenes.plane_strain import measures

orig = measures.Measures.incipient


class Done(Exception):
    pass


def incipient(self, fields, acoustic):
    found = orig(self, fields, acoustic)
    xy, area, rate = band_analysis.gather_cells(self.comm, self.specimen.centroids,
                                                self.specimen.areas, fields["rate"])
    nucleus, inner, outer = self.onset_annulus(acoustic)
    if self.comm.rank == 0:
        np.savez(sys.argv[2], xy=xy, area=area, rate=rate, nucleus=np.asarray(nucleus), inner=inner,
                 outer=outer, h=self.setup.h, inclinations=np.asarray(acoustic["inclinations_deg"]),
                 rays=np.asarray(found["incipient_rays"]),
                 ridge_rays=np.asarray(found["ridge_rays"]))
        print("onset rays", found, "acoustic", acoustic["inclinations_deg"], flush=True)
    raise Done


measures.Measures.incipient = incipient


MESH = ["--mesh-size", sys.argv[1]] if float(sys.argv[1]) > 0 else []
MODEL = ["--model", sys.argv[3]] if len(sys.argv) > 3 else []
try:
    main(["plane-strain", "--scene", os.environ.get("SCENE", "plane_strain"),
          "--out", sys.argv[2] + "_run", "--quiet", *MESH, *MODEL])
except Done:
    pass
