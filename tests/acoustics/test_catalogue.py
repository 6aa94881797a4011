"""Gutenberg–Richter statistics and the crack front of a catalogue."""
import numpy as np
import pytest

from icefrac_acoustics import Medium
from icefrac_acoustics.compare import first_sound_points, front_against_breaks
from icefrac_acoustics.crackfront import compare_fronts, crack_front, crack_speed
from icefrac_acoustics.gutenberg import (GutenbergRichter, completeness, loading_windows,
                                         sliding_b, statistics, windowed_statistics)


def gutenberg_richter(n, b, m_min, seed):
    """Magnitudes above ``m_min`` with N(≥ M) ∝ 10^(−bM), rounded to 0.1 as
    a catalogue gives them (m_min is a bin's lower edge, so the rounded
    values start at its centre)."""
    rng = np.random.default_rng(seed)
    return np.round((m_min + rng.exponential(np.log10(np.e) / b, n)) / 0.1) * 0.1


@pytest.mark.parametrize("b", [0.8, 1.0, 1.5])
def test_aki_utsu_b_recovers_the_b_of_a_complete_catalogue(b):
    """3,000 magnitudes of a given b: Mc falls 0.2 above the first bin
    (maximum curvature + 0.2), b comes back within 8 %, and its bootstrap
    interval holds the truth and is about as wide as b/√N says."""
    m = gutenberg_richter(3000, b, -2.05, seed=int(10 * b))
    s = statistics(m)
    assert s["mc"] == pytest.approx(-2.0 + 0.2)
    assert s["b"] == pytest.approx(b, rel=0.08)
    assert s["b_lo"] < b < s["b_hi"]
    width = (s["b_hi"] - s["b_lo"]) / (2 * 1.96)
    assert 0.5 < width / (s["b"] / np.sqrt(s["events_above_mc"])) < 2.0


def test_completeness_rises_where_small_events_are_missed():
    """A catalogue that hears half its events 0.3 below some M and none
    0.6 below: maximum curvature finds its completeness above the loss."""
    m = gutenberg_richter(5000, 1.0, -2.55, seed=3)
    rng = np.random.default_rng(4)
    heard = rng.uniform(size=m.size) < np.clip((m + 2.5) / 0.6, 0.0, 1.0)
    assert completeness(m[heard]) >= -2.0


def test_no_b_without_enough_events_or_magnitudes():
    few = statistics(gutenberg_richter(8, 1.0, -2.05, seed=1))
    assert few["b"] is None and "needs 10 events" in few["note"]
    narrow = statistics(np.repeat([-2.2, -2.1, -2.0, -1.9], [40, 12, 25, 20]))
    assert narrow["b"] is None and "in 2 bin(s)" in narrow["note"]
    assert statistics([])["note"] == "no events"
    with pytest.raises(ValueError, match="GutenbergRichter.min_events"):
        GutenbergRichter(min_events=1)


def test_statistics_along_the_loading():
    """The load history's peak and its 50 % post-peak point split the
    events into three windows that hold them all; b per window of events."""
    t = np.linspace(0.0, 10.0, 1001)
    force = np.interp(t, [0.0, 2.0, 5.0, 10.0], [0.0, 1e6, 4e5, 1e5])
    windows = loading_windows({"t_s": t, "jack_force_n": force})
    names = [name for name, _, _ in windows]
    assert names == ["before_peak", "peak_to_half_post_peak", "after_half_post_peak"]
    assert windows[0][2] == pytest.approx(2.0) and windows[1][2] == pytest.approx(4.5, abs=0.02)
    times = np.sort(np.random.default_rng(5).uniform(0.0, 10.0, 600))
    m = gutenberg_richter(600, 1.0, -2.05, seed=6)
    per = windowed_statistics(times, m, windows)
    assert sum(w["events"] for w in per.values()) == 600
    rows = sliding_b(times, m, events_per_window=100, step=50)
    assert len(rows) == 11 and all(0.6 < b < 1.6 for _, b, _, _ in rows)
    assert loading_windows({"t_s": t, "jack_force_n": np.minimum(t, 5.0)})[-1][0] == \
        "before_peak"


def test_the_crack_tip_runs_ahead_and_is_not_moved_back():
    """Jumps along y = 15 from a notch tip at (10, 15), some behind the tip
    and one far off with a large error: the tip is the farthest well-located
    jump so far; against itself its error is nil; the speed is the floe's
    measure."""
    t = np.array([0.0, 0.002, 0.004, 0.05, 0.052, 0.06, 0.2])
    x = np.array([10.5, 11.0, 11.6, 11.2, 12.4, 28.0, 13.0])
    y = np.full(7, 15.0)
    sigma = np.array([0.2, 0.2, 0.2, 0.2, 0.2, 5.0, 0.2])
    front = crack_front(t, x, y, (10.0, 15.0), sigma)
    np.testing.assert_allclose(front["tip_x_m"], [10.5, 11.0, 11.6, 11.6, 12.4, 12.4, 13.0])
    speed = crack_speed(t, x, y)
    # pairs less than 10 ms apart: 0.5 m, 0.6 m, 1.2 m and 15.6 m over 2, 2, 2 and 8 ms
    assert speed["speed_m_s"] == pytest.approx(np.median([250.0, 300.0, 600.0, 1950.0]))
    assert speed["speed_pairs"] == 4
    c = compare_fronts(front, front, speed, speed)
    assert c["tip_error_m_max"] == 0.0 and c["speed_ratio"] == 1.0
    shifted = dict(front, tip_x_m=front["tip_x_m"] + 2.0)
    assert compare_fronts(shifted, front, speed, speed)["tip_within_fraction"] == 0.0


def test_the_acoustics_package_stands_alone_and_defines_the_floes_crack_speed():
    """Every module of icefrac_acoustics imports without the YADE plug-in's
    package (icefloe) on the path, and the floe's crack_path speed is the
    acoustics' own definition, not a copy of it."""
    import pathlib
    import subprocess
    import sys

    import icefrac_acoustics
    package = pathlib.Path(icefrac_acoustics.__file__).parent
    names = sorted(p.stem for p in package.glob("*.py") if p.stem != "__main__")
    code = ("import importlib, sys\n"
            "sys.modules['icefloe'] = None  # any import of it fails\n"
            f"for name in {names!r}:\n"
            "    importlib.import_module('icefrac_acoustics.' + name)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from icefloe import crackpath
    assert crackpath.crack_speed is crack_speed


@pytest.mark.parametrize("events", [0, 120])
def test_the_b_value_figures_legend_names_the_jack_load_however_few_the_events(events, caplog):
    """Fewer events than a window (a short floe's catalogue): no b to draw, but
    the load is, and the legend says so without matplotlib's complaint."""
    from icefrac_acoustics.plots import plot_b_against_time
    t = np.linspace(0.0, 2.0, events)
    rows = sliding_b(t, gutenberg_richter(events, 1.0, -1.0, seed=3)) if events else []
    history = {"t_s": np.linspace(0.0, 2.0, 50), "jack_force_n": np.linspace(0.0, 5e5, 50)}
    with caplog.at_level("WARNING"):
        ax = plot_b_against_time(rows, None, history, loading_windows(history))
    labels = [text.get_text() for text in ax.get_legend().get_texts()]
    assert "jack load" in labels and ("b, record" in labels) == bool(events)
    assert not [r for r in caplog.records if "legend" in r.getMessage()]


def test_the_located_tip_is_set_against_the_break_logs_tip_of_the_same_points():
    """A catalogue that places every jump where its first sound comes from,
    (α₁/c)·L/2 behind its midpoint, has the break log's tip exactly; placed
    at the midpoints it would be that far ahead. The speed compared with is
    the floe's own, of the midpoints."""
    medium = Medium.default()
    n, origin = 8, (10.0, 15.0)
    breaks = {"t_s": 0.002 * np.arange(n), "x_m": 10.5 + 0.5 * np.arange(n),
              "y_m": np.full(n, 15.0), "length_m": np.full(n, 0.55), "nx": np.zeros(n),
              "ny": np.ones(n)}
    x, y = first_sound_points(breaks, medium)
    speed = crack_speed(breaks["t_s"], x, y)
    heard = front_against_breaks(crack_front(breaks["t_s"], x, y, origin), speed, breaks,
                                 medium, origin)
    assert heard["tip_error_m_max"] == pytest.approx(0.0, abs=1e-12)
    midpoints = crack_front(breaks["t_s"], breaks["x_m"], breaks["y_m"], origin)
    ahead = front_against_breaks(midpoints, speed, breaks, medium, origin)
    assert ahead["tip_error_m_median"] == pytest.approx(
        0.5 * 0.55 * medium.ice.speed_m_s / medium.water.speed_m_s)
    assert heard["true_speed_m_s"] == crack_speed(breaks["t_s"], breaks["x_m"],
                                                  breaks["y_m"])["speed_m_s"]
