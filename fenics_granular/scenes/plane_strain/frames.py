"""XDMF files of a plane-strain run that grow frame by frame (ParaView's Xdmf3 reader, meshio's
`TimeSeriesReader`, h5py): a running or killed run can be opened at any time.

Layout in the run's folder:

    mesh.h5                    the mesh in a fixed order: points (M, 2) [m], cells (N, 3|4),
                               cell_centroids (N, 2) [m]; written once, atomically
    frames/frame_00007.h5      frame 7: one dataset per field in that order, attribute time;
                               written by rank 0, atomically (temp file, fsync, rename)
    <field>.xdmf               one per field (displacement, eps_s, shear_strain_rate, mu_bar,
                               beta, q, p; eps_s_nonlocal with an internal length): the mesh
                               grid and a temporal collection of the frames
                               on disk, rewritten atomically after every frame

Cell fields are DG0 cell averages (exact for the quadrature data), the displacement the P2
field's vertex values.  Every frame is gathered on rank 0 and placed by position (cell
centroids, vertex coordinates) into the order of mesh.h5, so a restart on another rank count
or partition continues the same files; `truncate` drops frames written after a checkpoint.
"""
from __future__ import annotations

import io

import numpy as np

from ... import files

CELL_FIELDS = {"eps_s": "eps_s", "rate": "shear_strain_rate", "mu_bar": "mu_bar", "beta": "beta",
               "q": "q", "p": "p"}      # cell field -> XDMF file and dataset name
DISPLACEMENT = "displacement"
FIELD_FILES = (DISPLACEMENT, *CELL_FIELDS.values())
MESH, FRAMES = "mesh.h5", "frames"


def frame_path(out, index):
    return out / FRAMES / f"frame_{index:05d}.h5"


def _h5_bytes(datasets, attrs=None):
    """An HDF5 file in memory holding `datasets` ({name: array}) and root `attrs`."""
    import h5py

    buf = io.BytesIO()
    with h5py.File(buf, "w") as f:
        for name, data in datasets.items():
            f.create_dataset(name, data=data)
        f.attrs.update(attrs or {})
    return buf.getvalue()


class FrameStore:
    """The growing XDMF files of one `Specimen` in folder `out` (collective methods)."""

    def __init__(self, specimen, out):
        from .figures import cell_polygons

        self.specimen, self.out, self.comm = specimen, out, specimen.comm
        field = specimen.problem.field       # the internal length's ε̄, written beside the rest
        self.cell_fields = {**CELL_FIELDS, **({field.name: field.name} if field else {})}
        self.field_files = (DISPLACEMENT, *self.cell_fields.values())
        V = specimen.V
        self.n_nodes = V.dofmap.index_map.size_local
        nodes = V.tabulate_dof_coordinates()[: self.n_nodes, :2]
        polys = cell_polygons(specimen.sample.mesh, specimen.rule.n_cells)
        parts = self.comm.gather((specimen.centroids, polys, nodes), root=0)
        self.times = []                    # of the frames on disk, in order (rank 0)
        if self.comm.rank == 0:
            cell_xy, polys, nodes = (np.concatenate([p[k] for p in parts]) for k in range(3))
            self.mesh = self._canonical_mesh(cell_xy, polys)
            self.at_cell, self.at_node = self._placement(cell_xy, nodes)

    # -- the mesh and where each rank's rows go ---------------------------------------------
    def _canonical_mesh(self, cell_xy, polys):
        """mesh.h5 as read back, or built from the gathered cells (sorted by centroid) and
        written."""
        import h5py

        path = self.out / MESH
        if path.exists():
            with h5py.File(path, "r") as f:
                return {k: f[k][()] for k in ("points", "cells", "cell_centroids")}
        scale = max(float(np.ptp(cell_xy)), 1e-300)
        order = np.lexsort(np.round(cell_xy / scale * 1e9).T[::-1])       # by x, then y
        points, cells = np.unique(polys[order].reshape(-1, 2), axis=0, return_inverse=True)
        mesh = {"points": points, "cells": cells.reshape(len(order), -1).astype(np.int64),
                "cell_centroids": cell_xy[order]}
        self.out.mkdir(parents=True, exist_ok=True)
        files.write_atomic(path, _h5_bytes(mesh))
        return mesh

    def _placement(self, cell_xy, nodes):
        """Indices into the gathered cell rows / node rows of each mesh.h5 cell / point."""
        from ...fem.restart_rows import match_rows

        return (match_rows(cell_xy, self.mesh["cell_centroids"], "frame cells (mesh.h5)"),
                match_rows(nodes, self.mesh["points"], "frame vertices (mesh.h5)"))

    # -- frames ------------------------------------------------------------------------------
    def save_frame(self, index, t, fields):
        """Write frame `index` at time `t` [time unit] from this rank's owned-cell `fields` and the
        committed displacement, then the XDMF files; returns index + 1 (collective)."""
        u = self.specimen.problem.u
        bs = self.specimen.V.dofmap.index_map_bs
        mine = {k: np.asarray(fields[k]) for k in self.cell_fields}
        mine["u"] = u.x.array[: self.n_nodes * bs].reshape(self.n_nodes, bs)
        parts = self.comm.gather(mine, root=0)
        if self.comm.rank == 0:
            joined = {k: np.concatenate([p[k] for p in parts]) for k in mine}
            data = {self.cell_fields[k]: joined[k][self.at_cell].reshape(-1, 1)
                    for k in self.cell_fields}
            uv = joined["u"][self.at_node]
            data[DISPLACEMENT] = np.hstack([uv, np.zeros((len(uv), 3 - uv.shape[1]))])
            frame_path(self.out, index).parent.mkdir(parents=True, exist_ok=True)
            files.write_atomic(frame_path(self.out, index),
                               _h5_bytes(data, {"time": float(t), "index": index}))
            self.times = self.times[:index] + [float(t)]
            self.write_xdmf()
        self.comm.barrier()
        return index + 1

    def truncate(self, keep):
        """Keep frames 0..keep-1 (a restart: later ones were written after its checkpoint), drop
        interrupted writes, rewrite the XDMF files (collective)."""
        if self.comm.rank == 0:
            folder = self.out / FRAMES
            if folder.exists():
                files.remove_temporaries(folder)
                for f in folder.glob("frame_*.h5"):
                    if int(f.stem.split("_")[1]) >= keep:
                        f.unlink()
            files.remove_temporaries(self.out)
            self.times = [t for t, _ in read_frames(self.out, fields=())][:keep]
            self.write_xdmf()
        self.comm.barrier()

    def write_xdmf(self):
        """Every <field>.xdmf for the frames in `times` (rank 0)."""
        mesh = self.mesh
        for name in self.field_files:
            text = xdmf_text(name, len(mesh["points"]), mesh["cells"].shape, self.times)
            files.write_atomic(self.out / f"{name}.xdmf", text)


def remove_outputs(out):
    """Delete the XDMF outputs of an earlier run in `out` (a fresh start)."""
    import shutil

    shutil.rmtree(out / FRAMES, ignore_errors=True)
    files.remove_temporaries(out)
    for name in FIELD_FILES:
        for suffix in (".xdmf", ".h5"):
            (out / f"{name}{suffix}").unlink(missing_ok=True)
    (out / MESH).unlink(missing_ok=True)


def cell_areas(out):
    """Areas [m²] of the cells of `out`'s mesh.h5, in its order (that of `read_frames`)."""
    import h5py

    from ...analysis.band import polygon_areas

    with h5py.File(out / MESH, "r") as f:
        return polygon_areas(f["points"][()][f["cells"][()]])


def read_frames(out, fields=tuple(CELL_FIELDS)):
    """[(t, {field: (N,) values in mesh.h5 order, "cell_xy": centroids [m]})] of the frames on disk,
    in order (`fields`: cell field names of `CELL_FIELDS`; () for the times only)."""
    import h5py

    paths = sorted((out / FRAMES).glob("frame_*.h5")) if (out / FRAMES).exists() else []
    xy = None
    if fields:
        with h5py.File(out / MESH, "r") as f:
            xy = f["cell_centroids"][()]
    frames = []
    for path in paths:
        with h5py.File(path, "r") as f:
            arrays = {k: f[CELL_FIELDS[k]][()].ravel() for k in fields}
            frames.append((float(f.attrs["time"]), {**arrays, "cell_xy": xy}))
    return frames


# XDMF templates: a long line of the file is split into adjacent literals (the text is unchanged)
_GRID = ("""      <Grid Name="{name}" GridType="Uniform">
        <xi:include xpointer="xpointer(/Xdmf/Domain/Grid[@GridType='Uniform'][1]/"""
         """*[self::Topology or self::Geometry])" />
        <Time Value="{time!r}" />
        <Attribute Name="{name}" AttributeType="{kind}" Center="{center}">
          <DataItem Dimensions="{rows} {cols}" Format="HDF" NumberType="Float" Precision="8">"""
         """{frame}:/{name}</DataItem>
        </Attribute>
      </Grid>
""")


def xdmf_text(name, n_points, cells_shape, times):
    """The XDMF 3 text of field `name` over frames 0..len(times)-1 (mesh.h5 and frames/*.h5)."""
    n_cells, nv = cells_shape
    topology = "Triangle" if nv == 3 else "Quadrilateral"
    node = name == DISPLACEMENT
    rows, cols = (n_points, 3) if node else (n_cells, 1)
    grids = "".join(_GRID.format(name=name, time=float(t), kind="Vector" if node else "Scalar",
                                 center="Node" if node else "Cell", rows=rows, cols=cols,
                                 frame=f"{FRAMES}/frame_{k:05d}.h5") for k, t in enumerate(times))
    return (f"""<?xml version="1.0"?>
<Xdmf Version="3.0" xmlns:xi="http://www.w3.org/2001/XInclude">
  <Domain>
    <Grid Name="mesh" GridType="Uniform">
      <Topology TopologyType="{topology}" NumberOfElements="{n_cells}" NodesPerElement="{nv}">
        <DataItem Dimensions="{n_cells} {nv}" NumberType="Int" Precision="8" Format="HDF">"""
            f"""{MESH}:/cells</DataItem>
      </Topology>
      <Geometry GeometryType="XY">
        <DataItem Dimensions="{n_points} 2" Format="HDF" NumberType="Float" Precision="8">"""
            f"""{MESH}:/points</DataItem>
      </Geometry>
    </Grid>
    <Grid Name="{name}" GridType="Collection" CollectionType="Temporal">
{grids}    </Grid>
  </Domain>
</Xdmf>
""")
