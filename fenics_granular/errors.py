"""Parameter validation: every refusal names the parameter, its value and the allowed range."""
import difflib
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


class RegularizationWarning(UserWarning):
    """A gradient law whose modulus g no longer keeps short waves stable (the band can narrow
    with the mesh)."""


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


def closest(name, choices, cutoff=0.6):
    """The one of `choices` nearest to a misspelled `name` (difflib ratio >= `cutoff`), or None."""
    near = difflib.get_close_matches(str(name), sorted(map(str, choices)), n=1, cutoff=cutoff)
    return near[0] if near else None


def did_you_mean(names, choices, cutoff=0.6):
    """"; did you mean 'x'?" for the nearest of `choices` to each of `names` ("" if none is
    near)."""
    names = [names] if isinstance(names, str) else names
    pairs = [(n, closest(n, choices, cutoff)) for n in names]
    hints = [f"{m!r}" if len(pairs) == 1 else f"{m!r} for {n!r}" for n, m in pairs if m is not None]
    return f"; did you mean {' and '.join(hints)}?" if hints else ""
