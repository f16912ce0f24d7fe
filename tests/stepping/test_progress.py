"""The progress line's fraction and ETA (stepping.progress): from the recent rate, unknown
until two steps are in and while the strain does not grow."""
import pytest

from fenics_granular.stepping.progress import Progress, format_eta


def test_eta_follows_the_recent_rate():
    p = Progress(target=0.08, window=2)
    assert p.record(0.0, 0.0) == (0.0, None)
    fraction, eta = p.record(10.0, 0.01)
    assert fraction == pytest.approx(0.125) and eta == pytest.approx(70.0)
    p.record(20.0, 0.02)
    fraction, eta = p.record(40.0, 0.025)           # slower: window (10 s, 0.01) -> (40 s, 0.025)
    assert fraction == pytest.approx(0.3125) and eta == pytest.approx(0.055 * 30.0 / 0.015)


def test_eta_is_unknown_while_the_strain_runs_back():
    p = Progress(target=0.08)
    p.record(0.0, 0.03)
    assert p.record(5.0, 0.029)[1] is None


@pytest.mark.parametrize("seconds, text", [(None, "eta --"), (41.6, "eta 42 s"), (185, "eta 3m05s"),
                                           (3725, "eta 1h02m")])
def test_format(seconds, text):
    assert format_eta(seconds) == text
