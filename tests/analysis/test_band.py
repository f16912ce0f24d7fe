"""Band detection on synthetic cell fields with known geometry."""
import numpy as np
import pytest

from fenics_granular.analysis.band import analyse, fit_segments, in_band, weighted_mean

from synthetic_fields import H, W, band_rate, cells, h, top_hat


@pytest.mark.parametrize("angle", [63.0, 117.0, 55.3, 40.0])
def test_single_band_angle_and_width(angle):
    xy, area = cells()
    rate = 0.01 + band_rate(xy, (W / 2, H / 2), angle)
    rep = analyse(xy, area, rate, 1.15 + 0.2 * rate, 0.1 * rate, h)
    seg = rep.dominant
    assert seg.inclination_deg == pytest.approx(angle, abs=1.0)
    assert seg.acute_deg == pytest.approx(min(angle, 180 - angle), abs=1.0)
    assert rep.mu_bar_in_band > rep.mu_bar_out_band
    # the profile exp(−(d/3 mm)²) + 0.01 crosses 2× its mean m at d = 3 mm·√(−ln(2m − 0.01));
    # the strip the fit keeps is 16–30 % narrower than that crossing (measured on these four)
    crossing = 2 * 0.003 * np.sqrt(-np.log(2 * weighted_mean(rate, area) - 0.01))
    assert 0.6 < seg.width / crossing < 1.0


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
    """What a different partition does: the same cells in another order, not sorted back,
    give the same report to round-off (the sums run in another order)."""
    xy, area = cells(3)
    rate = 0.01 + band_rate(xy, (W / 2, H / 2), 58.0)
    p = np.random.default_rng(5).permutation(len(xy))
    a, b = (analyse(x, w, r, r, r, h) for x, w, r in ((xy, area, rate), (xy[p], area[p], rate[p])))
    assert b.band_fraction == pytest.approx(a.band_fraction, rel=1e-12)
    assert b.rate_in_band == pytest.approx(a.rate_in_band, rel=1e-12)
    assert len(a.segments) == len(b.segments) >= 1
    for s, t in zip(a.segments, b.segments):
        assert t.inclination_deg == pytest.approx(s.inclination_deg, abs=1e-9)
        assert (t.width, t.length) == pytest.approx((s.width, s.length), rel=1e-9)


@pytest.mark.parametrize("angle", [30.0, 63.0, 117.0])
def test_top_hat_band_width_length_and_averages(angle):
    """A band of known geometry (80 × 6 mm through the centre, 2 mm jittered cells) and known
    fields: its width to 0.4 mm and length to 1 mm (measured 0.2 mm and 0.6 mm), the band
    fraction exact, and the in/out averages of β, μ̄ and rate exact."""
    xy, area, band = top_hat(angle, length=0.08, width=0.006)
    rate = np.where(band, 0.5, 0.01)
    beta, mu_bar = np.where(band, 0.12, 0.02), np.where(band, 1.42, 1.15)
    rep = analyse(xy, area, rate, mu_bar, beta, h)
    seg = rep.dominant
    assert seg.inclination_deg == pytest.approx(angle, abs=2.0)     # measured within 1.3°
    assert seg.width == pytest.approx(0.006, abs=4e-4)
    assert seg.length == pytest.approx(0.08, abs=1e-3)
    assert rep.band_fraction == pytest.approx(band.mean(), rel=1e-12)
    got = (rep.beta_in_band, rep.beta_out_band, rep.mu_bar_in_band, rep.mu_bar_out_band,
           rep.rate_in_band, rep.rate_out_band)
    assert got == pytest.approx((0.12, 0.02, 1.42, 1.15, 0.5, 0.01), rel=1e-12)


def test_a_rate_at_exactly_k_times_the_mean_is_not_in_the_band():
    """The criterion is 'exceeds k × mean': half the cells at 2, half at 0 (mean 1, k = 2)."""
    rate = np.tile([2.0, 0.0], 50)
    assert not in_band(rate, np.ones(100), k=2.0).any()
    rate[0] = 2.5                                   # mean 1.005: only that cell exceeds 2.01
    assert np.flatnonzero(in_band(rate, np.ones(100), k=2.0)).tolist() == [0]


@pytest.mark.parametrize("angle", [40.0, 55.0, 117.0])
@pytest.mark.parametrize("width", [0.004, 0.010, 0.016, 0.024])
def test_the_adaptive_fit_sees_a_band_many_cells_wide(angle, width):
    """Top-hat bands 2 to 12 cells wide (2 mm cells): the fixed fit's cut-off of TUKEY_CELLS
    cells caps the width it sees at ~4 cells (7.5–7.9 mm for bands of 10–24 mm, measured) and
    turns its angle by up to 11°; the adaptive one finds the width to 5 % and the angle to 1.5°
    (measured: 2.1 %, 1.1°), and on a band two cells wide it gives the fixed fit's width (both
    within 10 % of the band's, measured 9 %: a band two jittered cells wide)."""
    xy, area, band = top_hat(angle, length=0.08, width=width)
    rate = np.where(band, 0.5, 0.01)
    fixed, adaptive = (analyse(xy, area, rate, rate, rate, h, adaptive=a).dominant
                       for a in (False, True))
    assert adaptive.width == pytest.approx(width, rel=0.1 if width <= 2 * h else 0.05)
    assert adaptive.inclination_deg == pytest.approx(angle, abs=1.5)
    if width <= 2 * h:
        assert adaptive.width == pytest.approx(fixed.width, rel=1e-3)
    else:
        assert fixed.width < 0.8 * width


def test_polygon_areas_of_a_triangle_a_square_and_a_jittered_grid():
    """The shoelace areas: ½ for the unit right triangle, 1 for the unit square (either
    orientation), and the jittered grid's cells sum to the sample's area."""
    from fenics_granular.analysis.band import polygon_areas

    tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    assert polygon_areas([tri]) == pytest.approx([0.5], rel=1e-15)
    assert polygon_areas([square, square[::-1]]) == pytest.approx([1.0, 1.0], rel=1e-15)
    x, y = np.meshgrid(np.linspace(0, W, 9), np.linspace(0, H, 15))
    pts = np.stack([x, y], -1)
    quads = np.stack([pts[:-1, :-1], pts[:-1, 1:], pts[1:, 1:], pts[1:, :-1]], 2).reshape(-1, 4, 2)
    assert polygon_areas(quads).sum() == pytest.approx(W * H, rel=1e-12)
