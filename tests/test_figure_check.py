"""The figure checks of tests/figure_check.py fail on blank figures (a blank two-panel figure with
axes labels, legends and a colour bar is 13.5 kB, more than the old "> 10 kB" check asked) and
pass once the data are drawn."""
import numpy as np
import pytest

from fenics_granular import plots
from figure_check import assert_colour_mapped_lines, assert_curves, assert_field


def _two_panels(path, curves):
    plt = plots.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    x = np.linspace(0, 1, 200) if curves else np.array([])
    for a in ax:
        a.plot(x, np.sin(3 * x), label="first")
        a.plot(x, np.cos(3 * x), label="second")
        a.set(xlabel="strain", ylabel="ratio")
        a.legend()
        a.grid(alpha=0.3)
    return plots.save(fig, path)


def _contour(path, cells):
    from matplotlib.collections import PolyCollection

    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(3.8, 5.6))
    x, y = np.meshgrid(np.arange(8), np.arange(14))
    squares = [[(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)] for i, j in zip(x.ravel(), y.ravel())]
    pc = PolyCollection(squares if cells else [], array=np.arange(len(squares) if cells else 0, dtype=float),
                        cmap="viridis")
    pc.set_clim(0, 112)
    ax.add_collection(pc)
    ax.set(xlim=(0, 8), ylim=(0, 14), aspect="equal")
    fig.colorbar(pc, ax=ax)
    return plots.save(fig, path)


def test_blank_line_figure_fails_and_drawn_one_passes(tmp_path):
    blank = _two_panels(tmp_path / "blank.png", curves=False)
    assert blank.stat().st_size > 10_000                  # what the old size check accepted
    with pytest.raises(AssertionError, match="pixels of colours"):
        assert_curves(blank, 2)
    with pytest.raises(AssertionError, match="of the pixels coloured"):
        assert_colour_mapped_lines(blank)
    drawn = _two_panels(tmp_path / "drawn.png", curves=True)
    assert_curves(drawn, 2)
    assert_colour_mapped_lines(drawn)


def test_blank_field_figure_fails_and_drawn_one_passes(tmp_path):
    with pytest.raises(AssertionError, match="of the pixels coloured"):
        assert_field(_contour(tmp_path / "blank.png", cells=False))
    assert_field(_contour(tmp_path / "drawn.png", cells=True))
