"""Crack-path measures of run.json (pure numpy)."""
import numpy as np
import pytest

from icefloe import crackpath


def test_a_straight_crack_along_the_line():
    """Breaks every metre along y = L/2 at 500 m/s: all in the band, no spread."""
    x = np.arange(10.0, 30.0)
    t = (x - 10.0) / 500.0
    m = crackpath.path_measures(t, x, np.full_like(x, 15.0), 30.0)
    assert m["fraction_in_band"] == 1.0 and m["band_m"] == 3.0
    assert m["reach_x_m"] == 29.0
    assert m["spread_m"] == 0.0
    assert m["speed_m_s"] == pytest.approx(500.0)
    assert m["speed_pairs"] == len(x) - 1 and m["same_step_pairs"] == 0


def test_a_crack_that_turns_off_the_line():
    """Half the breaks beyond the 3 m band: the fraction, reach and spread say so."""
    x = np.array([10.5, 11.5, 12.5, 13.5, 14.0, 14.5, 15.0, 15.5])
    y = np.array([15.0, 14.0, 13.0, 12.5, 11.5, 10.0, 9.0, 8.0])
    t = np.arange(8) * 0.5          # far apart in time: no speed
    m = crackpath.path_measures(t, x, y, 30.0)
    assert m["fraction_in_band"] == 0.5
    assert m["reach_x_m"] == 13.5
    assert m["spread_m"] == pytest.approx(np.sqrt(np.mean((y - 15.0)**2)))
    assert m["speed_m_s"] is None and m["speed_pairs"] == 0


def test_speed_skips_same_step_pairs_and_long_gaps():
    t = np.array([0.0, 0.0, 0.002, 0.5, 0.504])
    x = np.array([10.0, 11.0, 12.0, 13.0, 14.0])
    m = crackpath.crack_speed(t, x, np.zeros(5))
    assert m["same_step_pairs"] == 1 and m["speed_pairs"] == 2
    assert m["speed_m_s"] == pytest.approx(np.median([1.0 / 0.002, 1.0 / 0.004]))


def test_windows_of_the_record():
    b = {"t_s": np.array([1.0, 2.0, 3.0]), "x_m": np.array([10.0, 12.0, 14.0]),
         "y_m": np.array([15.0, 15.0, 25.0])}
    rec = crackpath.run_measures(b, 30.0, 2.5)
    assert rec["whole_record"]["breaks"] == 3 and rec["to_half_post_peak"]["breaks"] == 2
    assert rec["to_half_post_peak"]["fraction_in_band"] == 1.0
    assert crackpath.run_measures(b, 30.0, None)["to_half_post_peak"] is None


def test_no_breaks_and_bad_input():
    m = crackpath.path_measures([], [], [], 30.0)
    assert m["breaks"] == 0 and m["fraction_in_band"] is None and m["reach_x_m"] is None
    with pytest.raises(ValueError, match="time order"):
        crackpath.path_measures([1.0, 0.0], [1.0, 2.0], [0.0, 0.0], 30.0)
