"""Figures checked by what they show, not by their file size: the pixels of the plotted data.

Line plots: each data curve is drawn in a colour of matplotlib's cycle (C0, C1, ...) and a
legend shows a ~30 px sample of it, so a curve counts as drawn when its colour covers many
more pixels than a legend sample (`curve_pixels`).  Field plots (contours, tripcolor): the
viridis cells cover a large part of the picture, a colour bar alone a few per cent
(`coloured_fraction`: pixels whose channels differ, i.e. not white, grey or black).
tests/test_figure_check.py shows both checks failing on blank figures.
"""
import numpy as np

CYCLE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
LEGEND_SAMPLE = 150          # px: more than a legend's line sample at the figures' 130 dpi


def _rgb(png):
    from matplotlib.image import imread

    return imread(str(png))[..., :3]


def curve_pixels(png, k):
    """Pixels of `png` within 0.1 (per channel) of colour C`k` of the cycle."""
    rgb = _rgb(png)
    want = np.array([int(CYCLE[k][i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int(np.count_nonzero(np.abs(rgb - want).max(axis=-1) < 0.1))


def coloured_fraction(png):
    """Fraction of the pixels of `png` that are coloured (max - min channel > 0.2)."""
    rgb = _rgb(png)
    return float(np.mean(rgb.max(axis=-1) - rgb.min(axis=-1) > 0.2))


def assert_curves(png, n_curves, per_curve=3 * LEGEND_SAMPLE):
    """The first `n_curves` cycle colours each cover at least `per_curve` pixels."""
    counts = [curve_pixels(png, k) for k in range(n_curves)]
    assert min(counts) >= per_curve, f"{png}: pixels of colours C0..C{n_curves - 1}: {counts}"


def assert_coloured(png, fraction):
    """At least `fraction` of the picture is coloured."""
    got = coloured_fraction(png)
    assert got >= fraction, f"{png}: {got:.4f} of the pixels coloured, expected >= {fraction}"


def assert_field(png):
    """A drawn field: a fifth of the picture coloured (a colour bar alone: ~6 %)."""
    assert_coloured(png, 0.2)


def assert_colour_mapped_lines(png):
    """Lines in colours of a colour map (e.g. profiles at time stations): 0.5 % of the picture
    coloured (a blank figure's legend samples: < 0.1 %)."""
    assert_coloured(png, 0.005)
