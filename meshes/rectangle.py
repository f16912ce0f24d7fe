"""Write the plane-strain sample as a gmsh .msh file (to inspect in gmsh, or to load elsewhere).

    /usr/bin/python3 meshes/rectangle.py OUT.msh [--h MM] [--width MM] [--height MM] [--quads]
                                                [--refine-disc X Y R H  (all mm)]

The scenes mesh the same geometry in memory (`fenics_granular.fem.rectangle_sample`) unless
their [sample] mesh_file names a .msh.  The tests' meshes are committed here, written by this
script with gmsh 4.8 (Debian 12), so that another gmsh cannot move the numbers they pin:
    rect80x140_h8_delaunay.msh    --h 8                (482 triangles)
    rect80x140_h16_delaunay.msh   --h 16               (120 triangles)
    rect40x140_h4_delaunay.msh    --width 40 --h 4     (916 triangles)
Physical groups: curves bottom = 1, top = 2, left = 3, right = 4; surface body = 1.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import gmsh  # noqa: E402

from fenics_granular.fem.compression import Disc  # noqa: E402
from fenics_granular.fem.mesh import ALGORITHMS, build_rectangle_model  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="output .msh path")
    ap.add_argument("--h", type=float, default=2.0, help="element size in mm (default 2)")
    ap.add_argument("--width", type=float, default=80.0, help="width (x) in mm (default 80)")
    ap.add_argument("--height", type=float, default=140.0, help="height (y) in mm (default 140)")
    ap.add_argument("--quads", action="store_true", help="quadrilaterals instead of triangles")
    ap.add_argument("--algorithm", choices=sorted(ALGORITHMS), default="delaunay",
                    help="gmsh triangle algorithm (default delaunay, as the plane-strain "
                         "scene: no 60° edge rows for bands to follow)")
    ap.add_argument("--refine-disc", type=float, nargs=4, metavar=("X", "Y", "R", "H"),
                    help="smaller elements H in the disc of centre (X, Y) and radius R (mm)")
    args = ap.parse_args(argv)
    mm = 1e-3
    refine = None
    if args.refine_disc:
        x, y, r, h = args.refine_disc
        refine = Disc((x * mm, y * mm), r * mm, h * mm)
    try:
        build_rectangle_model(args.width * mm, args.height * mm, args.h * mm, args.quads, refine,
                              args.algorithm)
        gmsh.write(args.out)
        n = len(gmsh.model.mesh.getElementsByType(3 if args.quads else 2)[0])
        print(f"{args.out}: {n} {'quadrilaterals' if args.quads else 'triangles'}")
    finally:
        gmsh.model.remove()
    return 0


if __name__ == "__main__":
    sys.exit(main())
