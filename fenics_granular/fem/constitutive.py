"""The material of the Gauss points: one `Material` per zone, the return map run per zone, and
the stress/tangent written into the quadrature functions the forms read.

Zones let a scene give a weak disc its own parameters: `return_map` takes one `Material`, so
each zone's points are mapped in one vectorised call on their own sub-state.  The merged
`Update` over all points is built only when asked for (commit, fields), not every iteration.
"""
from __future__ import annotations

import numpy as np

from ..material.return_map import APEX, State, Update, return_map
from ..material.tensors import elastic_matrix

IN_PLANE = [0, 1, 3]          # Mandel indices xx, yy, √2xy of the 4-component rows
_FIELDS = ("stress", "strain", "eps_s", "eps_v", "rate")


class MaterialPoints:
    """`state` (all owned points, committed) and the zones [(Material, point indices | None)]."""

    def __init__(self, rule, material, zones, state):
        self.rule, self.state = rule, state
        owner = np.zeros(rule.n_cells, dtype=np.int32)
        mats = [material]
        for k, (cells, mat) in enumerate(zones, start=1):
            cells = np.asarray(cells, dtype=np.int64)
            owner[cells[cells < rule.n_cells]] = k
            mats.append(mat)
        pts = np.repeat(owner, rule.n_points)
        self.groups = [(m, np.flatnonzero(pts == k)) for k, m in enumerate(mats) if (pts == k).any()]
        if len(self.groups) == 1:
            self.groups = [(self.groups[0][0], None)]   # one zone: no gather/scatter at all
        self.refresh()

    def refresh(self):
        """Rebuild the per-zone sub-states after `state` changed (commit)."""
        self._subs = [self.state if idx is None else State(*(getattr(self.state, f)[idx] for f in _FIELDS))
                      for _, idx in self.groups]

    def return_map(self, strain, dt, guess=None):
        """Return-map every zone from the committed state → `Trial`.  guess: a Trial whose
        Δλ warm-starts the local Newton (the previous global iteration)."""
        parts = []
        for k, ((mat, idx), sub) in enumerate(zip(self.groups, self._subs)):
            eps = strain if idx is None else strain[idx]
            warm = None if guess is None else guess.parts[k].eps_s - sub.eps_s
            parts.append(return_map(mat, sub, eps, dt, guess=warm))
        return Trial(parts, [idx for _, idx in self.groups], self.rule.size)

    def write(self, trial, sigma, tangent, apex_stiffness):
        """Stress and tangent of `trial` into the quadrature functions (see the two parts)."""
        self.write_stress(trial, sigma)
        self.write_tangent(trial, tangent, apex_stiffness)

    def write_stress(self, trial, sigma):
        """In-plane stress into the owned entries of `sigma`, ghosts updated."""
        n = self.rule.size
        sig = sigma.x.array[: 3 * n].reshape(n, 3)
        for (_, idx), part in zip(self.groups, trial.parts):
            sel = slice(None) if idx is None else idx
            for i, a in enumerate(IN_PLANE):     # column copies: no (N, 3) temporaries
                sig[sel, i] = part.stress[:, a]
        sigma.x.scatter_forward()

    def write_tangent(self, trial, tangent, apex_stiffness):
        """In-plane tangent block (+ apex_stiffness·C at apex points, Jacobian only) into the
        owned entries of `tangent`, ghosts updated.  Builds the (lazy) tangent of `trial`."""
        n = self.rule.size
        tan = tangent.x.array[: 9 * n].reshape(n, 3, 3)
        for (mat, idx), part in zip(self.groups, trial.parts):
            sel = slice(None) if idx is None else idx
            T = part.tangent
            for i, a in enumerate(IN_PLANE):
                for j, b in enumerate(IN_PLANE):
                    tan[sel, i, j] = T[:, a, b]
            apex = np.flatnonzero(part.regime == APEX)
            if apex_stiffness > 0 and len(apex):
                C = elastic_matrix(mat.K, mat.G, 4)[np.ix_(IN_PLANE, IN_PLANE)]
                tan[apex if idx is None else idx[apex]] += apex_stiffness * C
        tangent.x.scatter_forward()


class Trial:
    """The per-zone Updates of one return map; `update` merges them over all points."""

    def __init__(self, parts, indices, n):
        self.parts, self.indices, self.n = parts, indices, n
        self.failed = sum(p.failed for p in parts)
        self._merged = parts[0] if indices[0] is None else None

    @property
    def update(self):
        if self._merged is None:
            self._merged = _merge(self.parts, self.indices, self.n)
        return self._merged


def _merge(parts, indices, n):
    out = {}
    for name in ("strain", "stress", "tangent", "eps_s", "eps_v", "rate", "mu_bar", "beta",
                 "regime", "iterations"):
        ref = getattr(parts[0], name)
        arr = np.zeros((n,) + ref.shape[1:], dtype=ref.dtype)
        for part, idx in zip(parts, indices):
            arr[idx] = getattr(part, name)
        out[name] = arr
    width = max(len(p.residuals) for p in parts)
    residuals = [max(p.residuals[i] for p in parts if i < len(p.residuals)) for i in range(width)]
    out["_tangent"] = out.pop("tangent")
    return Update(**out, residuals=residuals, failed=sum(p.failed for p in parts))
