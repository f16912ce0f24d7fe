"""Band detection on synthetic cell fields with known geometry."""
import numpy as np
import pytest

from fenics_granular.analysis.band import analyse, fit_segments, gather_cells, in_band

from synthetic_fields import H, W, band_rate, cells, h


@pytest.mark.parametrize("angle", [63.0, 117.0, 55.3, 40.0])
def test_single_band_angle_and_width(angle):
    xy, area = cells()
    rate = 0.01 + band_rate(xy, (W / 2, H / 2), angle)
    rep = analyse(xy, area, rate, 1.15 + 0.2 * rate, 0.1 * rate, h)
    seg = rep.dominant
    assert seg.inclination_deg == pytest.approx(angle, abs=1.0)
    assert seg.acute_deg == pytest.approx(min(angle, 180 - angle), abs=1.0)
    assert rep.mu_bar_in_band > rep.mu_bar_out_band
    # in-band cells are those above 2× the mean: a band of a few mm, well under the sample
    assert 0.002 < seg.width < 0.012
    assert 0.01 < rep.band_fraction < 0.2


def test_two_crossing_segments():
    xy, area = cells(1)
    rate = 0.01 + band_rate(xy, (W / 2, H / 2), 60.0) + 0.6 * band_rate(xy, (W / 2, H / 2), 120.0)
    segs = analyse(xy, area, rate, rate, rate, h).segments
    found = sorted(s.inclination_deg for s in segs if s.weight_fraction > 0.1)
    assert found[0] == pytest.approx(60.0, abs=1.0)
    assert found[-1] == pytest.approx(120.0, abs=1.0)
    assert segs[0].inclination_deg == pytest.approx(60.0, abs=1.0)   # stronger one dominates


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_reflected_diamond_gives_four_segments(seed):
    """Smooth-platen pattern: a band from the left side reflects off both platens.  The four
    segments are short (45-80 mm over 2 mm jittered cells): each within 2°, on average < 1°."""
    xy, area = cells(seed)
    a, t = 57.0, np.tan(np.radians(57.0))
    # lines through mid-height of the left side, reflected at the platens (y = 0, y = H)
    corners = [(0.0, H / 2), (H / 2 / t, H), (H / 2 / t, 0.0)]
    rate = 0.01 + np.maximum.reduce([
        band_rate(xy, corners[0], a, lo=0, hi=H / 2 / np.sin(np.radians(a))),
        band_rate(xy, corners[0], 180 - a, lo=-H / 2 / np.sin(np.radians(a)), hi=0),
        band_rate(xy, corners[1], 180 - a, lo=-W, hi=0),
        band_rate(xy, corners[2], a, lo=0, hi=W)])
    m = in_band(rate, area)
    segs = fit_segments(xy[m], area[m], (area * rate)[m], h)
    big = [s for s in segs if s.weight_fraction > 0.1]
    assert len(big) == 4
    err = np.array([s.acute_deg - a for s in big])
    assert np.abs(err).max() < 2.0 and np.abs(err).mean() < 1.0
    assert sorted(s.inclination_deg > 90 for s in big) == [False, False, True, True]


def test_no_band_in_a_uniform_field():
    xy, area = cells()
    rep = analyse(xy, area, np.full(len(xy), 0.3), np.full(len(xy), 1.2), np.zeros(len(xy)), h)
    assert rep.band_fraction == 0.0 and np.isnan(rep.mu_bar_in_band) and rep.segments == []
    assert rep.mu_bar_out_band == pytest.approx(1.2)


def test_result_independent_of_cell_order():
    """What a different partition does: the same cells in another order give the same report."""
    xy, area = cells(3)
    rate = 0.01 + band_rate(xy, (W / 2, H / 2), 58.0)
    perm = np.random.default_rng(5).permutation(len(xy))
    reports = []
    for p in (np.arange(len(xy)), perm):
        g = gather_cells(None, xy[p], area[p], rate[p])
        reports.append(analyse(g[0], g[1], g[2], g[2], g[2], h).as_dict())
    assert reports[0] == reports[1]
