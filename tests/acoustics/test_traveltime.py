"""First arrivals from the ice at a hydrophone in the water, against the exact field."""
import numpy as np
import pytest

from icefrac_acoustics import Medium, synthesize
from icefrac_acoustics.traveltime import (ArraySeafloorPaths, TravelTimeTable, first_arrival,
                                          water_leg_times)

RANGES = np.array([1.0, 3.0, 6.0, 10.0, 20.0, 30.0])


def short_jumps(ranges, spacing_s):
    """Jumps of 5 cm (a point source for these times), across the line to the
    receiver at the origin (so the moving crack adds no delay), one every
    ``spacing_s``."""
    n = ranges.size
    return {"t_s": 0.01 + spacing_s * np.arange(n), "iter": np.arange(n, dtype=float),
            "id1": np.arange(n, dtype=float), "id2": np.arange(n) + 1.0, "x_m": ranges,
            "y_m": np.zeros(n), "length_m": np.full(n, 0.05), "nx": np.ones(n),
            "ny": np.zeros(n), "opening_m": np.full(n, 1e-5), "energy_j": np.ones(n),
            "tx": np.zeros(n), "ty": np.ones(n)}


@pytest.mark.parametrize("depth, ice", [(5.0, "fluid"), (15.0, "fluid"), (5.0, "elastic")])
def test_first_arrival_is_the_onset_of_the_exact_field(depth, ice):
    """The exact wavenumber-integral field (green.py; plate.py for the elastic
    plate, a crack at mid-thickness, whose first sound is its P wave at the
    same speed), sampled at 40 kHz: its onset (1 % of each jump's peak) comes
    within 0.07 ms (under three samples, the band limit's smear) of the
    refracted ray's time, at every range. The straight line from source to
    receiver (ice part at the ice's speed, water part at the water's) is
    never earlier (Fermat) and is late by milliseconds at 20 m and more."""
    medium, spacing = Medium.default(ice=ice), 0.08
    events = short_jumps(RANGES, spacing)
    record = synthesize(events, medium, (0.0, 0.0, depth), fs_hz=40000.0, window_s=0.05,
                        progress=False, source_depth_m=0.875)
    expected, _ = first_arrival(medium, RANGES, depth, source_depth_m=0.875)
    onsets = []
    for t0 in events["t_s"]:
        part = (record.t_s >= t0) & (record.t_s < t0 + spacing)
        p, t = record.p_pa[part], record.t_s[part] - t0
        onsets.append(t[np.argmax(np.abs(p) > 1e-2 * np.abs(p).max())])
    assert np.max(np.abs(np.array(onsets) - expected)) < 7e-5
    ice, water = medium.ice_bottom_m - 0.875, depth - medium.ice_bottom_m
    straight = np.hypot(RANGES, ice + water) * (ice / medium.ice.speed_m_s
                                                + water / medium.water.speed_m_s) / (ice + water)
    assert np.all(straight >= expected - 1e-9)
    assert np.all((straight - expected)[RANGES >= 20] > 1e-3)


@pytest.mark.parametrize("depth", [15.0, 25.0])
def test_a_crack_through_the_elastic_plate_is_first_heard_from_its_lower_end(depth):
    """The elastic ice's own source, spread over the plate's thickness
    (synthesis's default), heard below it: its onset follows the ray from the
    crack's lower end (first_arrival's default for the elastic ice) within
    three samples at 40 kHz at every range (0.04–0.07 ms measured), while
    a point at mid-depth would have it later by more than three samples
    where the ray is steep (0.17–0.25 ms within 6 m, 15 and 25 m deep)."""
    medium, spacing = Medium.default(ice="elastic"), 0.08
    events = short_jumps(RANGES, spacing)
    record = synthesize(events, medium, (0.0, 0.0, depth), fs_hz=40000.0, window_s=0.05,
                        progress=False)
    onsets = []
    for t0 in events["t_s"]:
        part = (record.t_s >= t0) & (record.t_s < t0 + spacing)
        p, t = record.p_pa[part], record.t_s[part] - t0
        onsets.append(t[np.argmax(np.abs(p) > 1e-2 * np.abs(p).max())])
    onsets, three_samples = np.array(onsets), 3 / 40000.0
    lower_end, _ = first_arrival(medium, RANGES, depth)
    assert np.all(np.abs(onsets - lower_end) < three_samples)
    mid_depth, _ = first_arrival(medium, RANGES, depth, medium.ice.thickness_m / 2)
    assert np.all((mid_depth - onsets)[RANGES <= 3.0] > three_samples)


def test_first_arrival_tends_to_the_lateral_wave_along_the_ice():
    medium, depth = Medium.default(), 5.0
    a1, a2 = medium.ice.speed_m_s, medium.water.speed_m_s
    r = np.array([10.0, 30.0, 100.0])
    time, slowness = first_arrival(medium, r, depth)
    lateral = r / a1 + (depth - medium.ice_bottom_m) * np.sqrt(a2 ** -2 - a1 ** -2)
    assert np.all(time >= lateral) and np.all(time - lateral < 2.5e-5)
    assert np.all(np.diff(slowness) > 0) and slowness[0] * a1 > 0.99
    assert abs(slowness[-1] * a1 - 1) < 1e-4
    # dT/dr is the ray's slowness.
    step = 1e-4
    numeric = (first_arrival(medium, r + step, depth)[0]
               - first_arrival(medium, r - step, depth)[0]) / (2 * step)
    assert np.allclose(numeric, slowness, rtol=1e-6)


def test_table_and_seafloor_paths():
    medium = Medium.default()
    table = TravelTimeTable(medium, 5.0, 40.0)
    r = np.linspace(0.0, 45.0, 91)
    assert np.allclose(table(r)[0], first_arrival(medium, r, 5.0)[0], atol=1e-9)
    paths = water_leg_times(medium, 0.0, 5.0, orders=1)
    # Straight down and up: the ice leg, then 53.25 m or 59.75 m of water.
    ice = 0.875 / medium.ice.speed_m_s
    assert paths == pytest.approx([ice + 53.25 / 1440.0, ice + 59.75 / 1440.0], rel=1e-9)


@pytest.mark.parametrize("ice", ["fluid", "elastic"])
def test_array_tables_of_seafloor_paths_follow_the_rays(ice):
    """The seafloor paths' times from range tables (what the locator's
    heard-again tests read) against the rays solved at each point of a 30 m
    floe (1.75–37 m from the hydrophones, within the tables' 40 m), to 1e-9 s,
    and their gradient against central differences of the rays, to 1e-7 s/m."""
    medium = Medium.default(ice=ice)
    xyz = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 12.0], [15.0, 31.75, 25.0]])
    table = ArraySeafloorPaths(medium, xyz, 40.0, orders=3)
    rng = np.random.default_rng(4)
    x, y = rng.uniform(0.0, 30.0, 50), rng.uniform(0.0, 30.0, 50)
    times, gradient = table(x, y, gradient=True)

    def rays(x, y):
        r = np.hypot(x[None] - xyz[:, :1], y[None] - xyz[:, 1:2])
        return np.moveaxis(water_leg_times(medium, r, xyz[:, 2:3], 3), 0, 1)

    assert times.shape == (3, 6, 50) and gradient.shape == (3, 6, 50, 2)
    assert np.abs(times - rays(x, y)).max() < 1e-9
    step = 1e-4
    for axis, (dx, dy) in enumerate(((step, 0.0), (0.0, step))):
        central = (rays(x + dx, y + dy) - rays(x - dx, y - dy)) / (2 * step)
        assert np.abs(gradient[..., axis] - central).max() < 1e-7
