"""Running one stability case: time it, catch its error, scan its numbers for NaN/Inf."""
from __future__ import annotations

import re
import time
from dataclasses import dataclass

import numpy as np

COLUMNS = ("case", "kind", "converged", "newton_mean", "newton_max", "cutbacks", "nan_seen",
           "wall_time_s", "check", "check_passed", "reason")


@dataclass
class Outcome:
    """What a case function returns: the Newton counts per step, whether its check holds."""

    iterations: np.ndarray
    check: str
    passed: bool
    arrays: tuple = ()
    cutbacks: int = 0
    reason: str = ""


def run_case(name, kind, fn, expect_error=None):
    """Run `fn() -> Outcome`.  `expect_error`: (exception type, regular expression its message
    must match, description) when the documented answer of the case is a named refusal rather
    than a solution; any other error — another type, another message, a timeout, a traceback —
    fails the case."""
    t0 = time.perf_counter()
    row = {"case": name, "kind": kind, "cutbacks": 0, "nan_seen": False}
    try:
        out = fn()
    except Exception as exc:  # a case must end in a named error, never in a traceback
        wall = time.perf_counter() - t0
        message = f"{type(exc).__name__}: {exc}".replace("\n", " ")
        expected = expect_error is not None and isinstance(exc, expect_error[0]) and \
            re.search(expect_error[1], str(exc)) is not None
        row.update(converged=False, newton_mean=0.0, newton_max=0, wall_time_s=wall,
                   check=(f"expected error: {expect_error[2]}" if expect_error
                          else "solution expected"),
                   check_passed=bool(expected), reason=message)
        return row
    wall = time.perf_counter() - t0
    its = np.asarray(out.iterations, dtype=float)
    nan = any(not np.all(np.isfinite(np.asarray(a, dtype=float))) for a in out.arrays)
    row.update(converged=True, newton_mean=float(its.mean()) if its.size else 0.0,
               newton_max=int(its.max()) if its.size else 0, cutbacks=out.cutbacks, nan_seen=nan,
               wall_time_s=wall, check=out.check, check_passed=bool(out.passed and not nan),
               reason=out.reason or ("" if out.passed else "check failed"))
    if expect_error is not None:
        row.update(check_passed=False, reason=f"expected {expect_error[2]}, got a solution")
    return row
