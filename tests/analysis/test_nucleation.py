"""The nucleating band on synthetic onset fields of known angle: both readings of
`analysis.nucleation`, and why the ridge model is the one to compare with the acoustic tensor."""
import numpy as np
import pytest

from fenics_granular.analysis.band import fit_segments
from fenics_granular.analysis.nucleation import incipient_angle, incipient_rays, ridge_rays

from synthetic_fields import band_rate, cells, h

ANNULUS = (0.009, 0.04)        # the default scene's: one cell beyond the 6 mm disc to 40 mm


def corner_ray(seed, angle, gradient):
    """A diffuse precursor from the bottom-left corner (rate raised by 30 %, 8 mm wide) at
    `angle` over a background 1 + g·x [1/m] and 2 % noise, as at the default scene's onset."""
    xy, area = cells(seed)
    rng = np.random.default_rng(seed)
    rate = 1.0 + xy @ np.asarray(gradient, dtype=float) + 0.02 * rng.standard_normal(len(xy))
    ahead = xy @ [np.cos(np.radians(angle)), np.sin(np.radians(angle))] > 0
    return xy, area, rate + 0.3 * band_rate(xy, (0.0, 0.0), angle, width=0.008) * ahead


@pytest.mark.parametrize("gradient", [(0.0, 0.0), (-5.0, 0.0), (0.0, 5.0), (10.0, 0.0), (5.0, -5.0)])
@pytest.mark.parametrize("angle", [55.0, 63.0])
def test_ridge_reads_a_corner_ray_over_a_sloping_background(angle, gradient):
    xy, area, rate = corner_ray(0, angle, gradient)
    rays = ridge_rays(xy, area, rate, (0.0, 0.0), *ANNULUS, h)
    assert len(rays) == 1 and rays[0][1] == 1.0
    assert incipient_angle(rays) == pytest.approx(angle, abs=0.4)


def test_principal_axes_lean_towards_a_higher_background():
    """The diffuse rate higher towards the free side (x = 0) tilts the principal axes of the
    excess by 4° and more, as the scene's onset reading sits 3–5° above the acoustic angle;
    the ridge model takes the background out (the test above)."""
    xy, area, rate = corner_ray(0, 55.0, (-5.0, 0.0))
    assert incipient_rays(xy, area, rate, (0.0, 0.0), *ANNULUS, h)[0][0] > 58.0
    assert ridge_rays(xy, area, rate, (0.0, 0.0), *ANNULUS, h)[0][0] == pytest.approx(55.0, abs=0.2)


def test_ridge_is_independent_of_the_cell_order():
    xy, area, rate = corner_ray(1, 55.0, (0.0, 5.0))
    perm = np.random.default_rng(3).permutation(len(xy))
    a = ridge_rays(xy, area, rate, (0.0, 0.0), *ANNULUS, h)
    b = ridge_rays(xy[perm], area[perm], rate[perm], (0.0, 0.0), *ANNULUS, h)
    assert np.allclose(a, b, rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("seed", [0, 1])
def test_both_readings_take_the_nucleating_band_not_the_far_field(seed):
    """A diffuse precursor (rate raised by 30 % over noise of 2 %) along rays at ±56° from a
    nucleus on the left side that turn to ±63° beyond 45 mm — as on the fine meshes, where the
    band curves into the platens' diamond.  The rays within 40 mm give 56° within 1°, each with
    half of the excess, by both readings; a straight fit of the whole pattern is pulled towards
    the far 63°."""
    xy, area = cells(seed)
    rng = np.random.default_rng(seed)
    nucleus = np.array([0.0, 0.07])
    near = np.linalg.norm(xy - nucleus, axis=1) < 0.045
    rate = 1.0 + 0.02 * rng.standard_normal(len(xy))
    for sign in (1.0, -1.0):
        bend = nucleus + 0.045 * np.array([np.cos(np.radians(56.0)), sign * np.sin(np.radians(56.0))])
        rate += 0.3 * band_rate(xy, nucleus, 90.0 - sign * 34.0) * near
        rate += 0.3 * band_rate(xy, bend, 90.0 - sign * 27.0, lo=0.0, hi=0.1) * ~near
    for read in (incipient_rays, ridge_rays):
        rays = read(xy, area, rate, nucleus, 0.009, 0.04, h)
        assert len(rays) == 2
        assert [a for a, _ in rays] == pytest.approx([56.0, 56.0], abs=1.0)
        assert [w for _, w in rays] == pytest.approx([0.5, 0.5], abs=0.1)
        assert incipient_angle(rays) == pytest.approx(56.0, abs=1.0)
    excess = area * np.clip(rate - rate.mean(), 0.0, None)
    whole = fit_segments(xy, area, excess, h, max_segments=1)[0]
    assert whole.acute_deg > 57.0
    assert np.isnan(incipient_angle([]))
