"""gmsh's 2D triangle algorithms by name (no imports: the scene set-up validates a name without
loading gmsh or dolfinx; `fem.mesh` passes the number to gmsh).

Frontal-Delaunay (gmsh's own default) grows near-equilateral patches whose edges run at 0° and
±60°, a preferred direction for shear bands; the plane-strain scenes mesh with "delaunay"
(docs/plane_strain.md)."""

ALGORITHMS = {"meshadapt": 1, "delaunay": 5, "frontal-delaunay": 6}
