"""The committed step of a `fem.problem.PlasticityProblem` as arrays: what a checkpoint
holds and a restart loads (`fem.restart_rows` tags the rows with their positions, so that a run
continues on any partition).

A mixin of the problem: it reads and sets the problem's committed state (`points`, `loads`,
`field`, the committed displacement and its last increment), which `PlasticityProblem` owns.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import restart_rows

if TYPE_CHECKING:
    from collections.abc import Mapping

    import numpy.typing as npt


class CommittedStep:
    """`step_arrays` / `load_step` (local order) and `checkpoint` / `restore` (position-tagged
    owned rows) of the committed step."""

    def step_arrays(self) -> dict[str, np.ndarray | float | bool]:
        """The committed step as local arrays in this rank's order: u and its last increment
        (dof values), the loads' data, the state before the last commit and the committed
        strain (per owned Gauss point), dt.  `load_step` replays it exactly."""
        du = np.zeros_like(self._u_committed) if self._du_last is None else self._du_last
        out = {"u": self._u_committed.copy(), "u_increment": du.copy(), "dt": self._dt_last,
               "has_increment": self._du_last is not None,
               "committed_strain": self.points.state_arrays()["strain"].copy(),
               **{"prev_" + k: v.copy() for k, v in self._prev_state.items()}}
        out.update({"load_" + k: v for k, v in self.loads.arrays().items()})
        if self.field is not None:
            out.update(self.field.arrays())
        return out

    def load_step(self, arrays: Mapping[str, npt.ArrayLike]) -> None:
        """Continue from `step_arrays()` of this mesh and partition (fem.restart_rows matches
        rows of another partition first): the state before that step is set and its law
        evaluation replayed at the committed strain over its dt, so the committed response
        (tangent, fields) is exactly what the uninterrupted run had."""
        prev = {k[5:]: np.asarray(v) for k, v in arrays.items() if k.startswith("prev_")}
        self.points.assign_state(prev)
        self._prev_state = self._copy_state()
        dt = float(arrays["dt"])
        has = bool(arrays["has_increment"])
        ebar = None
        if self.field is not None:
            self.field.load_arrays(arrays, has)
            ebar = self.field.at_points()
        strain = np.asarray(arrays["committed_strain"])
        trial = self.points.evaluate(strain, dt, nonlocal_value=ebar)
        self.points.commit(trial)
        self.committed_trial, self.trial, self.last_result = trial, None, None
        self._x_seen = None
        self._u_committed[:] = arrays["u"]
        self.u.x.array[:] = arrays["u"]
        self._du_last = np.array(arrays["u_increment"], dtype=float) if has else None
        self._dt_last = dt
        self.loads.load_arrays({k[5:]: v for k, v in arrays.items() if k.startswith("load_")},
                               has)
        self.points.write_stress(trial, self.sigma)

    def row_positions(self) -> restart_rows.RowPositions:
        """Positions of the local rows of `step_arrays()`: Gauss points, displacement nodes
        (and the nonlocal field's nodes)."""
        imap = self.V.dofmap.index_map
        field = {}
        if self.field is not None:
            W = self.field.space
            field = {"field_nodes": W.tabulate_dof_coordinates()[:, :2],
                     "field_owned": W.dofmap.index_map.size_local}
        return restart_rows.RowPositions(self.rule.coordinates[:, :2],
                                         self.V.tabulate_dof_coordinates()[:, :2],
                                         imap.size_local, self.V.dofmap.index_map_bs, **field)

    def checkpoint(self) -> dict[str, np.ndarray]:
        """The committed step as position-tagged owned rows (see `fem.restart_rows`)."""
        return restart_rows.checkpoint(self.step_arrays(), self.row_positions())

    def restore(self, arrays: Mapping[str, npt.ArrayLike]) -> None:
        """Continue from `checkpoint()` rows of the same mesh, any partition: the rows are
        matched to this partition (`fem.restart_rows.restore_rows`), then loaded."""
        self.load_step(restart_rows.restore_rows(arrays, self.row_positions()))
