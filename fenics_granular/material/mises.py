"""von Mises plasticity with linear isotropic hardening: a second, small `Law`.

It shows what plugging another law into `fem.PlasticityProblem` takes, and it has closed forms
to test the plugin against (the collapse pressure of a thick cylinder, a homogeneous shear
patch).  Yield q = σy + H εp with q = √(3/2)‖dev σ‖ and εp the accumulated equivalent plastic
strain; associative flow; radial return, one step per point (no local iteration):

    Δεp = ⟨q_tr − σy − H εp,n⟩ / (3G + H),   dev σ = (1 − a) dev σ_tr,   a = 3G Δεp / q_tr,

and the consistent tangent  K 1⊗1 + 2G(1 − a) I_dev + (2Ga − 6G²/(3G + H)) n̂⊗n̂,
n̂ = dev σ_tr / ‖dev σ_tr‖.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import require, require_finite
from .law import IsotropicElastic, Law, Response
from .tensors import SQRT32, dev_projector, elastic_trial, identity

if TYPE_CHECKING:
    from .law import LawState


@dataclass(frozen=True)
class MisesLaw(IsotropicElastic, Law):
    """E [Pa], nu [-], sigma_y [Pa] (initial yield stress in q), H [Pa] (hardening modulus,
    >= 0)."""

    E: float
    nu: float
    sigma_y: float
    H: float = 0.0

    history = {"eps_p": 1}

    def __post_init__(self) -> None:
        for name in ("E", "nu", "sigma_y", "H"):
            require_finite(name, getattr(self, name))
        require("E", self.E, self.E > 0, "> 0 (Pa)")
        require("nu", self.nu, -1.0 < self.nu < 0.5, "in (-1, 0.5)")
        require("sigma_y", self.sigma_y, self.sigma_y > 0, "> 0 (Pa)")
        require("H", self.H, self.H >= 0, ">= 0 (Pa)")

    def evaluate(self, strain: np.ndarray, state: LawState, dt: float,
                 guess: Response | None = None) -> Response:
        """Radial return with linear isotropic hardening: Mandel strain rows (N, ncomp) → stress
        [Pa], consistent tangent [Pa] and the new state; dt [s] is not read."""
        K, G, H = self.K, self.G, self.H
        nc = strain.shape[1]
        one = identity(nc)
        s_tr, p, s_norm = elastic_trial(state.stress, strain - state.strain, K, G)
        q_tr = SQRT32 * s_norm
        f = q_tr - (self.sigma_y + H * state.eps_p)
        dl = np.where(f > 0.0, f / (3.0 * G + H), 0.0)
        a = np.divide(3.0 * G * dl, q_tr, out=np.zeros_like(q_tr), where=dl > 0)
        stress = s_tr * (1.0 - a)[:, None] + p[:, None] * one
        nhat = np.divide(s_tr, s_norm[:, None], out=np.zeros_like(s_tr), where=s_norm[:, None] > 0)
        C = self.elastic_tangent(nc)
        tangent = np.broadcast_to(C, (len(dl), nc, nc)).copy()
        pl = dl > 0
        if pl.any():
            Idev = dev_projector(nc)
            nn = nhat[pl, :, None] * nhat[pl, None, :]
            tangent[pl] -= 2.0 * G * a[pl, None, None] * Idev
            tangent[pl] += (2.0 * G * a[pl] - 6.0 * G * G / (3.0 * G + H))[:, None, None] * nn
        return Response(stress, strain.copy(), tangent, {"eps_p": state.eps_p + dl},
                        extra={"q": SQRT32 * s_norm * (1.0 - a), "plastic": pl.astype(float)})
