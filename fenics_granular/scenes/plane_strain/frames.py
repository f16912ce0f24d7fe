"""XDMF frames of a plane-strain run: stored per rank while it runs (``out/frames/``, so that a
restart on another rank count still places them), joined into one XDMF (+h5) per field at the end.

Fields: displacement (P1 interpolant), eps_s, shear_strain_rate, mu_bar, beta, q, p as DG0
cell averages (exact for the quadrature data).
"""
from __future__ import annotations

import numpy as np

from ...stepping import load_pieces

CELL_FIELDS = {"eps_s": "eps_s", "rate": "shear_strain_rate", "mu_bar": "mu_bar", "beta": "beta",
               "q": "q", "p": "p"}      # cell field -> XDMF file name


def frame_arrays(specimen, fields):
    """Arrays for one XDMF frame of this rank, each row with its position: owned-cell fields at
    the cell midpoints, the displacement of the owned nodes."""
    V, u = specimen.V, specimen.problem.u
    n, bs = V.dofmap.index_map.size_local, V.dofmap.index_map_bs
    return {"u": u.x.array[: n * bs].reshape(n, bs).copy(),
            "node_xy": V.tabulate_dof_coordinates()[:n, :2], "cell_xy": specimen.centroids,
            **{k: fields[k] for k in CELL_FIELDS}}


def save_frame(specimen, out, index, t, fields):
    """Store frame `index` (arrays per rank) for the XDMF written at the end; returns index + 1."""
    comm = specimen.comm
    folder = out / "frames"
    if comm.rank == 0:
        folder.mkdir(parents=True, exist_ok=True)
    comm.barrier()
    np.savez(folder / f"rank{comm.rank}of{comm.size}_frame{index}.npz", time=t,
             **frame_arrays(specimen, fields))
    return index + 1


def frame_files(out):
    """{frame index: [its per-rank .npz files]} in out/frames (of any rank count)."""
    by_index = {}
    for f in (out / "frames").glob("rank*of*_frame*.npz"):
        by_index.setdefault(int(f.stem.split("frame")[1]), []).append(f)
    return by_index


def load_frames(out):
    """[(t, arrays of all ranks joined)] of the stored frames, in order (any rank count)."""
    frames = []
    for _, files in sorted(frame_files(out).items()):
        arr = load_pieces(sorted(files))
        frames.append((float(arr.pop("time")), arr))
    return frames


def write_xdmf(specimen, folder, frames):
    """XDMF (+h5) per field over `frames` (see `load_frames`), placed on this specimen's
    partition by position; the specimen's displacement is left as it was."""
    from ...fem.checkpoint import match_rows
    from ...fem.output import FieldWriter, dg0_functions

    mesh, u = specimen.sample.mesh, specimen.problem.u
    nodes = specimen.V.tabulate_dof_coordinates()[:, :2]
    u_keep = u.x.array.copy()
    with FieldWriter(folder, mesh) as w:
        for t, arr in frames:
            at_node = match_rows(arr["node_xy"], nodes, "frame nodes")
            at_cell = match_rows(arr["cell_xy"], specimen.centroids, "frame cells")
            u.x.array[:] = arr["u"][at_node].reshape(-1)
            funcs = dg0_functions(mesh, {CELL_FIELDS[k]: arr[k][at_cell] for k in CELL_FIELDS})
            w.write([u] + list(funcs.values()), t)
    u.x.array[:] = u_keep
