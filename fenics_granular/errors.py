"""Parameter validation: every refusal names the parameter, its value and the allowed range."""
import math
import warnings


class ParameterError(ValueError):
    """A parameter or input lies outside its allowed range."""


class PlaneStrainBoundWarning(UserWarning):
    """μ = β + μ̄ can reach the plane-strain bound where no limit state exists."""


class LockingWarning(UserWarning):
    """A displacement space that locks under plastic flow (linear triangles)."""


class ResolutionWarning(UserWarning):
    """A mesh coarser than the internal length of a nonlocal law (the band is not resolved)."""


class OptionWarning(UserWarning):
    """A PETSc option PETSc did not read, next to one it did (a misspelled name)."""


def require(name, value, ok, allowed):
    """Raise `ParameterError` naming `name`, `value` and the `allowed` range unless `ok`."""
    if not ok:
        raise ParameterError(f"{name} = {value!r} is not allowed; expected {allowed}")


def require_finite(name, value, allowed="a finite number"):
    require(name, value, isinstance(value, (int, float)) and math.isfinite(value), allowed)


def require_positive(name, value):
    require_finite(name, value)
    require(name, value, value > 0, "> 0")


def warn(message):
    warnings.warn(message, PlaneStrainBoundWarning, stacklevel=3)
