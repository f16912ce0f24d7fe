"""Output helpers: DG0 Functions from cell values, XDMF writers (one field per file).

Quadrature functions are never written directly (XDMFFile.write_function segfaults on them in
dolfinx 0.5.2): `PlasticityProblem.cell_averages()` projects them onto DG0 first.  One field
per file because meshio's XDMF reader sees only the last temporal collection of a file.  The
P2 displacement is interpolated onto P1 before writing (XDMF keeps vertex values only).
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import dolfinx.fem

from . import compat

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping
    from os import PathLike

    import numpy.typing as npt

    import dolfinx.mesh

    from .quadrature import QuadratureRule


def dg0_functions(mesh: dolfinx.mesh.Mesh, cell_values: Mapping[str, npt.ArrayLike]
                  ) -> dict[str, dolfinx.fem.Function]:
    """{name: (n_owned_cells,) array} → {name: DG0 Function}, ghosts updated."""
    V0 = compat.lagrange_space(mesh, 0, family="DG")
    dofs = compat.cell_dofs(V0)[: compat.num_owned_cells(mesh), 0]
    out = {}
    for name, values in cell_values.items():
        f = dolfinx.fem.Function(V0, name=name)
        f.x.array[dofs] = np.asarray(values, dtype=float)
        f.x.scatter_forward()
        out[name] = f
    return out


def cell_averages(fields: Mapping[str, np.ndarray], rule: QuadratureRule,
                  mesh: dolfinx.mesh.Mesh) -> dict[str, dolfinx.fem.Function]:
    """DG0 Functions on `mesh` of the cell averages of the per-point `fields` {name: (N,)}
    at the points of `rule` (e.g. `PlasticityProblem.point_fields()`); regime is the cell
    maximum instead (1 if any point is on the cone, 2 if any is at the apex)."""
    cells = {name: (values.reshape(rule.n_cells, -1).max(axis=1) if name == "regime"
                    else rule.cell_average(values)) for name, values in fields.items()}
    return dg0_functions(mesh, cells)


def vertex_displacement(u: dolfinx.fem.Function) -> dolfinx.fem.Function:
    """P1 interpolant of a (P2) displacement, for XDMF."""
    mesh = u.function_space.mesh
    V1 = compat.lagrange_space(mesh, 1, shape=(mesh.geometry.dim,))
    u1 = dolfinx.fem.Function(V1, name=u.name)
    u1.interpolate(u)
    return u1


class FieldWriter:
    """One XDMF file per field in `directory`: `write(functions, t)` appends a time step.

    Functions are matched by name; a name seen for the first time opens `<name>.xdmf` and
    writes the mesh into it.  Use as a context manager or call `close()`."""

    def __init__(self, directory: str | PathLike[str], mesh: dolfinx.mesh.Mesh) -> None:
        self.directory = Path(directory)
        self.mesh = mesh
        self.files = {}
        if mesh.comm.rank == 0:
            self.directory.mkdir(parents=True, exist_ok=True)
        mesh.comm.barrier()

    def write(self, functions: Iterable[dolfinx.fem.Function], t: float) -> None:
        """Append one frame at time t [s] of each function (P2 as vertex values) to its own XDMF
        file, named after the function."""
        for f in functions:
            if compat.element_degree(f.function_space) > 1:
                f = vertex_displacement(f)
            xdmf = self.files.get(f.name)
            if xdmf is None:
                xdmf = compat.XDMFFile(self.mesh.comm, str(self.directory / f"{f.name}.xdmf"), "w")
                xdmf.write_mesh(self.mesh)
                self.files[f.name] = xdmf
            xdmf.write_function(f, float(t))

    def close(self) -> None:
        """Close every XDMF file (collective)."""
        for xdmf in self.files.values():
            xdmf.close()
        self.files = {}

    def __enter__(self) -> FieldWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
