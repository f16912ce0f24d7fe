"""Adaptive load-step sizes with cut-back: `StepControl`, `advance`, `SteppingError`.

Knows nothing of dolfinx: it drives a solver through three callbacks,

    solve(t_new, dt) -> (converged, iterations, residual_norms, reason)  # state untouched
    accept()                                                              # commit the step
    reject()                                                              # back to the committed

(`reason`: a short text, e.g. the SNES converged reason, that a failure report names), and an
optional ``on_failure(t_new, dt, iterations, reason)`` called after each rejected try.

Rules: a diverged step is halved and retried; a step that would need to be smaller than
nominal/2**max_cuts stops the run with `SteppingError` (so a run never crawls on with
vanishing steps); a non-converged step is never accepted or written.  After an
easy step (<= `easy_iterations` Newton iterations) the step grows by `grow`, never beyond the
nominal one; the last step is shortened to land exactly on the end time.  The sequence of
step sizes depends only on the Newton outcomes, so a restart repeats the same steps.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import require


class SteppingError(RuntimeError):
    """The load step could not be converged after the allowed number of cut-backs."""


@dataclass
class StepControl:
    """Step-size state, in the unit of the loop's "time" t (seconds, a scene's time unit, or
    whatever the loop advances, e.g. the axial strain): the nominal step `dt_nominal` (> 0),
    at most `max_cuts` halvings below it, growth by `grow` after a step of at most
    `easy_iterations` Newton iterations (the plane-strain scenes take 6), the current step
    `dt` (0: start at nominal) and the consecutive halvings `cuts`."""

    dt_nominal: float
    max_cuts: int = 8
    grow: float = 1.5
    easy_iterations: int = 4
    dt: float = 0.0
    cuts: int = 0               # consecutive halvings of the current step

    def __post_init__(self):
        nominal = self.dt_nominal
        ok = isinstance(nominal, numbers.Real) and math.isfinite(nominal) and nominal > 0
        require("dt_nominal", nominal, ok, "a finite number > 0")
        if self.dt <= 0:
            self.dt = self.dt_nominal

    def next_dt(self, t, t_end):
        """The step to take from t: the current one, shortened to land on t_end."""
        dt = min(self.dt, t_end - t)
        if t_end - (t + dt) < 1e-9 * self.dt_nominal:   # never leave a sliver at the end
            dt = t_end - t
        return dt

    @property
    def dt_min(self):
        return self.dt_nominal / 2.0 ** self.max_cuts

    def failed(self, t, reason):
        """Halve the step; stop once it would fall below dt_nominal / 2**max_cuts."""
        self.cuts += 1
        if 0.5 * self.dt < self.dt_min * (1 - 1e-12):
            raise SteppingError(
                f"load step at t = {t:.6g} did not converge with dt = {self.dt:.3g} = "
                f"nominal/2^{round(np.log2(self.dt_nominal / self.dt))} ({reason}); the smallest "
                f"step allowed is nominal/2^{self.max_cuts}: raise max_cuts "
                f"(StepControl(max_cuts=...) in a loop of your own, [solver] max_cuts in a "
                f"scene, whose --restart then continues from the last converged step) or "
                f"change the mesh/steps")
        self.dt *= 0.5

    def succeeded(self, iterations):
        """After a converged step of `iterations` Newton iterations: grow it if it was easy."""
        self.cuts = 0
        if iterations <= self.easy_iterations:
            self.dt = min(self.dt * self.grow, self.dt_nominal)

    def to_meta(self):
        """The step-size state as a dict (for a checkpoint's JSON)."""
        return asdict(self)


def advance(t, t_end, control, solve, accept, reject, on_failure=None):
    """Take one accepted step from time `t`; returns (t_new, dt, iterations, norms, cuts).

    Retries with halved steps until `solve` (4-tuple, see the module docstring) converges;
    raises `SteppingError` when the step would fall below `control.dt_min`."""
    cuts = 0
    while True:
        dt = control.next_dt(t, t_end)
        ok, iterations, norms, reason = solve(t + dt, dt)
        if ok:
            accept()
            control.succeeded(iterations)
            return t + dt, dt, iterations, norms, cuts
        reject()
        if on_failure is not None:
            on_failure(t + dt, dt, iterations, reason)
        control.failed(t, reason)
        cuts += 1
