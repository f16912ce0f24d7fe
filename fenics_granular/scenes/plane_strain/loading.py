"""How the plane-strain specimen is loaded: axial (platen) control, and lateral-expansion control
past a snap-back — a small state machine whose state is JSON-able for checkpoints.

"axial" mode prescribes the top displacement −εa(t − t_shift)·height; "lateral" mode (taken
over by the run when a step will not converge under axial control: a snap-back) prescribes
the mean lateral expansion c0 + rate·(t − t0) [m] instead and solves for the top displacement
(`fem.control.IndirectControl`), until the platen is one nominal step's travel past the
deepest position it had reached; then axial control resumes at the nominal rate, shifted in
time by t_shift.  `solve`, `accept` and `reject` are the callbacks of `stepping.advance`.
"""
from __future__ import annotations

import numpy as np


class Loading:
    """The loading state of a `Specimen`: `state` {"mode": "axial" | "lateral", ...}."""

    def __init__(self, specimen):
        self.specimen, self.setup = specimen, specimen.setup
        self.lateral = _lateral_control(specimen)
        self.state = {"mode": "axial", "t_shift": 0.0}
        self._widening = (0.0, 0.0)           # committed l·u before and after the last step [m]

    @property
    def mode(self):
        return self.state["mode"]

    # -- the callbacks of stepping.advance ----------------------------------------------
    def solve(self, t, dt):
        """Try the step to time t; (converged, iterations, residual norms, SNES reason)."""
        ld, problem = self.state, self.specimen.problem
        if ld["mode"] == "axial":
            self.specimen.platens.top.value = self.setup.top_displacement(t - ld["t_shift"])
            r = problem.solve(dt)
        else:
            self.lateral.target = ld["c0"] + ld["rate"] * (t - ld["t0"])
            r = problem.solve(dt, control=self.lateral)
        return r.converged, r.iterations, r.residual_norms, r.reason_name

    def accept(self):
        self.specimen.problem.commit()
        self.lateral.commit()
        self._widening = (self._widening[1], self.lateral.value())

    def reject(self):
        self.specimen.problem.reject()
        self.lateral.reject()

    # -- mode changes ---------------------------------------------------------------------
    @property
    def last_dt(self):
        """Length of the last committed step."""
        return self.specimen.problem.last_dt

    def switch_to_lateral(self, t):
        """Lateral control from time t on, at the lateral expansion rate of the last step;
        False when that rate is not positive (nothing to follow)."""
        before, now = self._widening
        rate = (now - before) / self.last_dt
        if not rate > 0:
            return False
        self.state = {"mode": "lateral", "c0": now, "t0": t, "rate": rate,
                      "t_shift": self.state["t_shift"], "deepest": self.specimen.axial_strain()}
        return True

    def resume_axial(self, t):
        """Back to axial control once the platen is a nominal step's travel past its deepest
        position (True if so): the turning points of the snap-back are behind."""
        ld, setup = self.state, self.setup
        ea = self.specimen.axial_strain()
        margin = setup.axial_strain_end / setup.steps
        if ld["mode"] != "lateral" or ea <= ld["deepest"] + margin:
            return False
        self.state = {"mode": "axial", "t_shift": t - ea / setup.axial_rate}
        return True

    def end_time(self):
        """When the test ends, in the current loading mode (no end under lateral control)."""
        if self.state["mode"] == "lateral":
            return np.inf
        return self.setup.total_time + self.state["t_shift"]

    def finished(self, t):
        """At the end time, or (under lateral control) at the final axial strain."""
        return (t >= self.end_time() * (1 - 1e-12)
                or self.specimen.axial_strain() >= self.setup.axial_strain_end * (1 - 1e-12))

    # -- checkpoint ------------------------------------------------------------------------
    def to_meta(self):
        """The loading state for the checkpoint's JSON."""
        return {"loading": self.state, "lateral": self.lateral.to_meta(),
                "widening": list(self._widening)}

    def load_meta(self, meta):
        """Restore the state `to_meta` wrote (a checkpoint without one keeps the initial state)."""
        if meta and "loading" in meta:
            self.state, self._widening = meta["loading"], tuple(meta["widening"][:2])
            self.lateral.load_meta(meta["lateral"])


def _lateral_control(specimen):
    """`IndirectControl` of the mean lateral expansion (right minus left face displacement
    averaged over the height [m]), with the top platen's displacement as its unknown."""
    import ufl

    from ...fem import LEFT, RIGHT
    from ...fem.control import IndirectControl

    v = ufl.TestFunction(specimen.V)
    sample = specimen.sample
    ds = ufl.Measure("ds", domain=sample.mesh, subdomain_data=sample.facet_tags)
    H = specimen.setup.height
    return IndirectControl(specimen.problem, specimen.platens.top,
                           v[0] / H * ds(RIGHT) - v[0] / H * ds(LEFT))
