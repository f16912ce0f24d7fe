"""Progress of a run towards its target: the fraction done and an ETA from the recent rate
(standard library only).

    progress = Progress(target=0.085)
    fraction, eta = progress.record(wall_time_s, axial_strain)   # eta [s], None if unknown

The ETA is (target − value) over the rate of the last `window` records (value per wall second),
so it follows a run that slows down (cut-backs, the band's nucleation); it is None until two
records are in, and while the value does not grow (a snap-back runs the strain back).
"""
from __future__ import annotations

from collections import deque


class Progress:
    """Fraction of `target` reached and the ETA [s] from the last `window` (wall, value) pairs."""

    def __init__(self, target: float, window: int = 10) -> None:
        self.target = float(target)
        self.recent = deque(maxlen=window + 1)

    def record(self, wall: float, value: float) -> tuple[float, float | None]:
        """Add the pair (wall time [s], value); the fraction of the target and the ETA [s]."""
        self.recent.append((float(wall), float(value)))
        (w0, v0), (w1, v1) = self.recent[0], self.recent[-1]
        fraction = v1 / self.target if self.target else float("nan")
        if len(self.recent) < 2 or v1 <= v0 or w1 <= w0:
            return fraction, None
        return fraction, max(self.target - v1, 0.0) * (w1 - w0) / (v1 - v0)


def format_eta(seconds: float | None) -> str:
    """"eta 42 s", "eta 3m05s", "eta 1h02m" ("eta --" when unknown)."""
    if seconds is None:
        return "eta --"
    s = int(round(seconds))
    if s < 60:
        return f"eta {s} s"
    if s < 3600:
        return f"eta {s // 60}m{s % 60:02d}s"
    return f"eta {s // 3600}h{s % 3600 // 60:02d}m"
