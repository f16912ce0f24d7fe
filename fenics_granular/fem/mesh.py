"""Generic meshing: gmsh models built on rank 0 and distributed to all ranks, as a `TaggedMesh`.

`from_gmsh` takes your own gmsh geometry; `rectangle_sample` meshes the rectangular sample of
the plane-strain tests and `msh_sample` reads one written by ``meshes/rectangle.py``.
Geometry in metres: x ∈ [0, width] (lateral), y ∈ [0, height] (axial), given explicitly (the
80 mm × 140 mm sample of Mooney et al., paper §4.2, is width=0.08, height=0.14).  Physical
groups (facet tags) BOTTOM, TOP, LEFT, RIGHT and the cell group BODY.

The compression test's own pieces — refinement zones (`Disc`, `Box`), the weak disc, platens
and lateral pressure — are in `fem.compression`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from mpi4py import MPI

from ..gmsh_algorithms import ALGORITHMS
from ..errors import require, require_positive

if TYPE_CHECKING:
    from collections.abc import Callable
    from os import PathLike

    import dolfinx.mesh

    from .compat import MeshTags

BOTTOM, TOP, LEFT, RIGHT = 1, 2, 3, 4
BODY = 1
FACET_NAMES = {"bottom": BOTTOM, "top": TOP, "left": LEFT, "right": RIGHT}


class RefinementZone(Protocol):
    """Where `rectangle_sample` puts smaller elements, of size `h` [m] (e.g.
    `fem.compression.Disc` or `Box`): `size_field(gmsh.model.mesh.field)` adds the zone's gmsh
    size field and returns its id."""

    h: float

    def size_field(self, field) -> int:
        """Add the zone's size field to `field` (gmsh.model.mesh.field); its id."""


@dataclass
class TaggedMesh:
    """A distributed mesh with its physical groups (cell and facet tags) and its extent
    (width, height [m]): what the meshing functions return.  `facets("top")` → local facet
    indices.  Not to be confused with a scene's specimen (e.g. the plane-strain scene's
    `Specimen`), which builds on a TaggedMesh: its weak disc, platens, loads and problem."""

    mesh: object
    cell_tags: object
    facet_tags: object
    width: float
    height: float

    def facets(self, name: str) -> np.ndarray:
        """Local indices of the facets of one side: "bottom", "top", "left" or "right"."""
        return self.facet_tags.find(FACET_NAMES[name])


def build_rectangle_model(width: float, height: float, h: float, quads: bool = False,
                          refine: RefinementZone | None = None, algorithm: str = "delaunay"
                          ) -> None:
    """Create and mesh the gmsh model "rectangle" (gmsh is initialised once per process).

    Triangles by default (`algorithm`, a key of `ALGORITHMS`).  Quads: a transfinite structured
    grid without refinement, blossom recombination with refinement (must give quads only:
    dolfinx refuses mixed meshes)."""
    import gmsh

    _init_gmsh()
    require_positive("width", width)
    require_positive("height", height)
    require_positive("h", h)
    require("h", h, h <= min(width, height) / 2,
            f"<= half the smaller side ({min(width, height) / 2:g} m)")
    require("mesh algorithm", algorithm, algorithm in ALGORITHMS,
            " or ".join(map(repr, ALGORITHMS)))
    # gmsh options outlive models: set every one this function relies on, so a sample does
    # not depend on what was meshed before it in the same process
    for key, val in (("Mesh.Algorithm", ALGORITHMS[algorithm]), ("Mesh.RecombineAll", 0),
                     ("Mesh.RecombinationAlgorithm", 1),
                     ("Mesh.MeshSizeExtendFromBoundary", 0 if refine is not None else 1),
                     ("Mesh.MeshSizeFromPoints", 1), ("Mesh.MeshSizeFactor", 1.0)):
        gmsh.option.setNumber(key, val)
    gmsh.model.add("rectangle")
    geo = gmsh.model.geo
    corners = ((0, 0), (width, 0), (width, height), (0, height))
    pts = [geo.addPoint(x, y, 0.0, h) for x, y in corners]
    lines = [geo.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]  # bottom, right, top, left
    surf = geo.addPlaneSurface([geo.addCurveLoop(lines)])
    geo.synchronize()
    for tag, line in ((BOTTOM, lines[0]), (RIGHT, lines[1]), (TOP, lines[2]),
                      (LEFT, lines[3])):
        gmsh.model.addPhysicalGroup(1, [line], tag)
    gmsh.model.addPhysicalGroup(2, [surf], BODY)
    for name, tag in FACET_NAMES.items():
        gmsh.model.setPhysicalName(1, tag, name)
    gmsh.model.setPhysicalName(2, BODY, "body")

    if refine is not None:
        _add_refinement(refine, h)
    if quads and refine is None:
        nx, ny = max(1, round(width / h)), max(1, round(height / h))
        for line, n in zip(lines, (nx, ny, nx, ny)):
            gmsh.model.mesh.setTransfiniteCurve(line, n + 1)
        gmsh.model.mesh.setTransfiniteSurface(surf)
    if quads:
        gmsh.model.mesh.setRecombine(2, surf)
    gmsh.model.mesh.generate(2)
    if quads:
        types = gmsh.model.mesh.getElementTypes(2)
        require("quads", "mixed triangle/quad mesh", list(types) == [3],
                "quadrilaterals only (try another h or refinement size)")


def _add_refinement(zone, h):
    """The zone's size field as the background mesh: `zone.h` inside, `h` outside."""
    import gmsh

    require_positive("refine.h", zone.h)
    if not callable(getattr(zone, "size_field", None)):
        raise TypeError(f"refine must be a Disc or Box, not {type(zone).__name__}")
    f = gmsh.model.mesh.field
    fid = zone.size_field(f)
    f.setNumber(fid, "VIn", zone.h)
    f.setNumber(fid, "VOut", h)
    f.setAsBackgroundMesh(fid)


def rectangle_sample(width: float, height: float, h: float, quads: bool = False,
                     refine: RefinementZone | None = None, comm: MPI.Comm = MPI.COMM_WORLD,
                     algorithm: str = "delaunay") -> TaggedMesh:
    """Mesh [0, width] × [0, height] on rank 0 and distribute it over `comm` → `TaggedMesh`.

    width, height, h (element size) in metres, no defaults (the paper's sample is 0.08 × 0.14);
    quads: quadrilaterals instead of triangles; refine: None or a `RefinementZone`
    (`fem.compression.Disc` or `Box`); algorithm: gmsh
    triangle algorithm (`ALGORITHMS`), "delaunay" by default as the plane-strain scenes: gmsh's
    own default "frontal-delaunay" grows patches whose edges run at 0° and ±60°, a preferred
    direction for shear bands.  Any other geometry or mesher: `from_gmsh`."""
    _init_gmsh()
    mesh, cell_tags, facet_tags = _distribute(
        lambda: build_rectangle_model(width, height, h, quads, refine, algorithm), comm)
    return TaggedMesh(mesh, cell_tags, facet_tags, width, height)


def msh_sample(path: str | PathLike[str], comm: MPI.Comm = MPI.COMM_WORLD) -> TaggedMesh:
    """Read a .msh written by ``meshes/rectangle.py`` (same physical groups) → `TaggedMesh`.
    (gmshio.read_from_msh is broken in dolfinx 0.5.2: rank 0 merges the file instead.)"""
    import gmsh

    _init_gmsh()
    mesh, cell_tags, facet_tags = _distribute(lambda: gmsh.merge(str(path)), comm)
    x = mesh.geometry.x
    width = comm.allreduce(float(x[:, 0].max()), op=MPI.MAX)
    height = comm.allreduce(float(x[:, 1].max()), op=MPI.MAX)
    return TaggedMesh(mesh, cell_tags, facet_tags, width, height)


def from_gmsh(build: Callable[[], object], comm: MPI.Comm = MPI.COMM_WORLD
              ) -> tuple[dolfinx.mesh.Mesh, MeshTags, MeshTags]:
    """Your own gmsh geometry as a distributed mesh: `build()` runs on rank 0 and must leave a
    meshed current gmsh model with physical groups (2D cells; facet groups for the boundary
    conditions) → (mesh, cell_tags, facet_tags).  gmsh is initialised once per process;
    errors inside `build` are raised on every rank."""
    _init_gmsh()
    return _distribute(build, comm)


def _distribute(make_model, comm):
    """Run `make_model` on rank 0 (errors re-raised on every rank, else the others hang), then
    distribute the gmsh model: (mesh, cell_tags, facet_tags)."""
    import gmsh

    import dolfinx.graph

    from . import compat
    from .partition import graph_partitioner

    try:
        err = None
        if comm.rank == 0:
            try:
                make_model()
            except Exception as exc:
                err = exc
        err = comm.bcast(err, root=0)
        if err is not None:
            raise err
        # a reproducible partition (`fem.partition`): the same ranks' cells on every run
        fallback = dolfinx.graph.partitioner()
        mesh, cell_tags, facet_tags = compat.model_to_mesh(gmsh.model, comm, 0, 2,
                                                           graph_partitioner(fallback))
    finally:
        if comm.rank == 0:
            gmsh.model.remove()
    mesh.topology.create_connectivity(mesh.topology.dim - 1, mesh.topology.dim)
    return mesh, cell_tags, facet_tags


_GMSH_READY = []


def _init_gmsh():
    """Initialise gmsh once per process and keep it (gmsh 4.8 cannot tell whether it is)."""
    import gmsh

    if not _GMSH_READY:
        gmsh.initialize(readConfigFiles=False)
        _GMSH_READY.append(True)
    gmsh.option.setNumber("General.Terminal", 0)
