"""The width of a localized zone of the gradient model against its closed form
(`material.gradient.zone_width`), on three meshes: the regularisation's length in numbers.

A uniaxial-strain column (gradient_cases.column: height L = 1 m, rollers on the sides) of the
softening von Mises law `gradient_cases.SofteningMises` (linear softening H from first yield,
gradient modulus g, internal length ℓ) with a weak zone of fixed size at mid-height.  Under
uniaxial strain the slope of q against εp along the path is H + G (the lateral stress follows
the plastic strain), so the zone's linearised equations are those of `width_from_slope` with
γ = g/(g + H + G): ℓ²ε̄'' = (1 − γ)ε̄ − α inside, ε̄ − ℓ²ε̄'' = εs.  The zone starts as the weak
zone, the neighbours yield as ε̄ spreads (their friction is lowered by g ε̄), and it widens to
the closed-form width, where it stays.  The top displacement snaps back (the rest of the
column unloads): the path is followed by an `fem.control.IndirectControl` of the opening
across mid-height (mean uy over (L/2, L/2 + a) minus that over (L/2 − a, L/2)), which also
picks the localized branch over the uniform one that displacement control finds.  The width
is measured on the last step's plastic increment: from midway between the outermost plastic
and the first elastic level of quadrature points on each side (an error of at most half a
level spacing at each edge)."""
from dataclasses import replace

import numpy as np
import pytest
import ufl

from fenics_granular.fem.control import IndirectControl
from fenics_granular.material.gradient import width_from_slope
from gradient_cases import SofteningMises, column

pytestmark = [pytest.mark.dolfinx,
              pytest.mark.filterwarnings("ignore::fenics_granular.errors.ResolutionWarning")]
G, L, SIGMA_Y = 1e6, 1.0, 1e5        # Pa, m, Pa (a yield stress far above the softening's reach)


def zone_width(y, increment):
    """Width [m] of the zone where `increment` > 0 (module docstring)."""
    levels, inverse = np.unique(np.round(y, 12), return_inverse=True)
    mean = np.bincount(inverse, increment) / np.bincount(inverse)
    on = np.flatnonzero(mean > 1e-6 * mean.max())
    lo, hi = on[0], on[-1]
    assert 0 < lo and hi < len(levels) - 1, "the zone reached the column's ends"
    return 0.5 * (levels[hi] + levels[hi + 1]) - 0.5 * (levels[lo] + levels[lo - 1])


def localized_width(n_rows, H, g, length, window, steps=100, opening_step=1e-5):
    """Follow the softening zone of the column (`n_rows` cells) for `steps` control steps, the
    opening measured over `window` [m] on each side of mid-height; returns (width of the last
    step's zone [m], Newton iterations of each step, top values)."""
    law = SofteningMises(E=2 * G, nu=0.0, sigma_y=SIGMA_Y, H1=H, eps1=0.0, H2=H, g=g,
                         length=length)
    problem, top = column(law, n_rows, replace(law, sigma_y=0.99 * SIGMA_Y), height=L,
                          weak_half_height=length)
    a = window
    v, y = ufl.TestFunction(problem.V), ufl.SpatialCoordinate(problem.V.mesh)[1]
    window = (ufl.conditional(ufl.And(y > L / 2, y < L / 2 + a), 1.0, 0.0)
              - ufl.conditional(ufl.And(y < L / 2, y > L / 2 - a), 1.0, 0.0))
    control = IndirectControl(problem, top, v[1] * window / (a * 0.02) * ufl.dx)
    top.value = 0.995 * 0.99 * SIGMA_Y / (2 * G) * L     # elastic, just below the weak yield
    assert problem.solve(1.0).converged
    problem.commit()
    control.commit()
    yq = problem.rule.coordinates[:, 1]
    iterations, tops = [], []
    for k in range(steps):
        before = problem.point_fields()["eps_p"].copy()
        control.target = control.value() + opening_step
        control.predict(1.0 if k else 0.0)
        result = problem.solve(1.0, control=control)
        assert result.converged, (k, result.reason_name)
        problem.commit()
        control.commit()
        iterations.append(result.iterations)
        tops.append(float(top.value))
    increment = problem.point_fields()["eps_p"] - before
    return zone_width(yq, increment), iterations, np.array(tops)


@pytest.mark.parametrize("n_rows", [50, 100, 200])
def test_the_zone_width_matches_the_closed_form_on_three_meshes(n_rows):
    """ℓ = 20 mm, H = −2G, g = 4G: closed form 181.4 mm; h = 20, 10, 5 mm.  Measured
    (2026-12-18): 180.0 / 177.5 / 177.5 mm (−0.8 / −2.1 / −2.1 %), the finer meshes still
    widening slowly; asserted within 5 %.  The top moves back (a snap-back the control
    follows) with 1–4 Newton iterations per step and no failure."""
    length, H, g = 0.02, -2 * G, 4 * G
    exact = width_from_slope(length, g / (g + H + G))
    assert exact == pytest.approx(0.18138, rel=1e-4)
    width, iterations, tops = localized_width(n_rows, H, g, length, window=0.75 * exact)
    print(f"h = {L / n_rows * 1e3:g} mm: width {width * 1e3:.2f} mm, closed form "
          f"{exact * 1e3:.2f} mm ({width / exact - 1:+.2%}), iterations {max(iterations)}")
    assert width == pytest.approx(exact, rel=0.05), (width, exact)
    assert np.all(np.diff(tops[10:]) < 0)             # the snap-back: the rest unloads
    assert max(iterations) <= 4


def test_the_zone_width_follows_the_internal_length_and_the_gradient_modulus():
    """Doubling ℓ doubles the width; a larger g widens it as the closed form says (γ → 1):
    ℓ = 40 mm (h = 10 mm) and ℓ = 20 mm with g = 8G (h = 10 mm), each within 5 %."""
    H = -2 * G
    for length, g in [(0.04, 4 * G), (0.02, 8 * G)]:
        exact = width_from_slope(length, g / (g + H + G))
        width, _, _ = localized_width(100, H, g, length, window=0.75 * exact, steps=150)
        print(f"l = {length * 1e3:g} mm, g = {g / G:g} G: width {width * 1e3:.2f} mm, closed "
              f"form {exact * 1e3:.2f} mm ({width / exact - 1:+.2%})")
        assert width == pytest.approx(exact, rel=0.05), (length, g, width, exact)
