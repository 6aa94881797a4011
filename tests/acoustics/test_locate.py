"""Crack jumps detected, located and sized from synthetic multichannel records."""
from dataclasses import asdict, replace
import json
import sys

import numpy as np
import pytest

from icefrac_acoustics import Medium, cli, synthesize
from icefrac_acoustics.catalogue import catalogue
from icefrac_acoustics.compare import catalogue_comparison, first_sound_points, match_breaks
from icefrac_acoustics.detect import CATALOGUE_PICKER, Picker, aic_pick, pick_record
from icefrac_acoustics.heardagain import inside_ellipse, seafloor_path_excess_db
from icefrac_acoustics.locate import PICK_STATES, Locator, locate
from icefrac_acoustics.noise import AmbientNoise, add_noise
from icefrac_acoustics.output import write_record
from icefrac_acoustics.sizes import SizeModel, event_sizes, station_corrections
from icefrac_acoustics.synthesis import Record
from icefrac_acoustics.traveltime import first_arrival, water_leg_times

FLOE = (0.0, 30.0, 0.0, 30.0)
FS = 20000.0
NOISE = AmbientNoise(80.0, "flat", seed=5)
QUIETER = AmbientNoise(75.0, "knudsen", seed=5)  # at 1 kHz: rougher than sea state 6
# Four hydrophones 1.75 m off the middle of each side of the 30 m floe, 5 m deep.
EDGES = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 5.0],
                  [15.0, -1.75, 5.0]])
# Few depths: the field is made once per depth.
ARRAYS = {
    "around the floe": EDGES,
    "beyond the corners, 12-20 m deep": np.array([[-2, -2, 12.0], [32, -2, 20.0],
                                                   [32, 32, 20.0], [-2, 32, 12.0]]),
    "in a line outside one edge": np.array([[0, -3, 5.0], [10, -3, 8.0], [20, -3, 5.0],
                                            [30, -3, 8.0]]),
    "under the floe, 8-12 m deep": np.array([[8, 8, 8.0], [22, 9, 12.0], [21, 22, 8.0],
                                             [9, 21, 12.0]]),
    "three, mixed depths": np.array([[-2, 5, 5.0], [32, 8, 12.0], [14, 33, 20.0]]),
}


def separated_jumps(n, length_m, seed, spacing_s=0.15, opening_m=None):
    """``n`` jumps at random places on the floe, ``spacing_s`` apart,
    random directions, opening at the paper's breaking strain (or
    ``opening_m``)."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n)
    length = np.full(n, float(length_m))
    return {"t_s": 0.05 + spacing_s * np.arange(n) + rng.uniform(0, 0.01, n),
            "iter": np.arange(n, dtype=float), "id1": np.arange(n, dtype=float),
            "id2": np.arange(n) + 1.0, "x_m": rng.uniform(2, 28, n),
            "y_m": rng.uniform(2, 28, n), "length_m": length, "nx": np.cos(angle),
            "ny": np.sin(angle),
            "opening_m": 9.6e-5 * length if opening_m is None else opening_m,
            "energy_j": np.ones(n)}


def noisy_record(events, hydrophones=EDGES, noise=NOISE):
    clean = synthesize(events, Medium.default(), hydrophones, fs_hz=FS,
                       duration_s=events["t_s"][-1] + 0.3, progress=False)
    return add_noise(clean, noise)


@pytest.fixture(scope="module")
def array_runs():
    """Ten jumps 150 ms apart, heard by each array of ``ARRAYS`` in noise."""
    events = separated_jumps(10, 0.55, seed=11)
    runs = {}
    for name, xyz in ARRAYS.items():
        location = locate(noisy_record(events, xyz), Medium.default(), region=FLOE,
                          progress=False)
        runs[name] = (location, catalogue_comparison(location.located, events,
                                                     Medium.default()))
    return events, runs


@pytest.mark.parametrize("name", list(ARRAYS))
def test_every_jump_is_located_on_any_array(array_runs, name):
    """Around the floe, beyond its corners deep down, in a line outside it,
    under it, or only three: the picks are grouped by the sources that explain
    them, not by their order, so each array locates all ten jumps (nine of
    the three hydrophones, which have nothing to check a fit with) and makes
    none up, the seafloor paths being recognised as the jumps heard again."""
    events, runs = array_runs
    location, comparison = runs[name]
    assert comparison["all"]["located"] >= (9 if len(ARRAYS[name]) == 3 else 10)
    assert comparison["false_events"] == 0
    assert location.meta["picks_heard_again"] > 0
    # A pick explains at most one jump.
    used = np.concatenate(location.members)
    assert used.size == np.unique(used).size


def test_error_ellipses_hold_the_truth_as_often_as_they_claim(array_runs):
    """Over the arrays, at least 90 % of the located jumps lie within their
    own 95 % error ellipse about where their first sound comes from."""
    events, runs = array_runs
    inside = [c["in_95_ellipse"] * c["located_events"] for _, c in runs.values()]
    total = sum(c["located_events"] for _, c in runs.values())
    assert sum(inside) / total >= 0.9


def test_located_where_the_first_sound_comes_from():
    """The synthetic source's first sound comes from (α₁/c) L/2 behind the
    link's midpoint (the paper's eq. 8 read through a first arrival in the
    ice): metre-long jumps are located there, within 0.3 m (median), and
    about a metre from their midpoints. (A metre-long jump spreads its sound
    over milliseconds: in the 80 dB of the other tests some hydrophones hear
    it less than 10 dB above the noise.)"""
    medium = Medium.default()
    events = separated_jumps(10, 1.2, seed=3)
    found = locate(noisy_record(events, noise=QUIETER), medium, region=FLOE,
                   progress=False).located
    matches = match_breaks(found, events)
    x, y = first_sound_points(events, medium)
    i, j = matches["located_index"], matches["break_index"]
    assert j.size >= 9
    assert np.median(np.hypot(found["x_m"][i] - x[j], found["y_m"][i] - y[j])) < 0.3
    assert 0.7 < np.median(matches["error_m"]) < 1.5


def test_against_a_break_log_without_jumps_every_located_event_is_false():
    located = {"t0_s": np.array([0.1, 0.3]), "x_m": np.array([5.0, 6.0]),
               "y_m": np.array([15.0, 15.0]), "sx_m": np.ones(2), "sy_m": np.ones(2),
               "cov_xy_m2": np.zeros(2), "st0_s": np.full(2, 1e-4)}
    nothing = {name: np.empty(0) for name in separated_jumps(1, 0.55, seed=1)}
    comparison = catalogue_comparison(located, nothing, Medium.default())
    assert comparison["jumps"] == comparison["bursts"] == 0
    assert comparison["false_events"] == 2 and comparison["all"]["located"] == 0


def test_jumps_15_ms_apart_are_told_apart_and_a_burst_is_one_event():
    """Pairs of jumps: 15 ms apart, both are located; 0.5 ms apart (the
    second lost in the first's sound), one event per pair and none made up."""
    rng = np.random.default_rng(4)
    first = separated_jumps(6, 0.55, seed=4, spacing_s=0.25)
    angle = rng.uniform(0, 2 * np.pi, 6)
    for delay_s, both in ((0.015, True), (0.0005, False)):
        second = dict(first, t_s=first["t_s"] + delay_s,
                      x_m=first["x_m"] + 1.5 * np.cos(angle),
                      y_m=first["y_m"] + 1.5 * np.sin(angle))
        events = {k: np.column_stack([first[k], second[k]]).ravel() for k in first}
        found = locate(noisy_record(events), Medium.default(), region=FLOE,
                       progress=False).located
        matches = match_breaks(found, events)
        if both:
            assert matches["break_index"].size >= 11
        else:
            comparison = catalogue_comparison(found, events, Medium.default(),
                                              burst_gap_s=0.002)
            assert comparison["all"]["located"] == 6 and comparison["false_events"] == 0


@pytest.mark.parametrize("ice", ["fluid", "elastic"])
def test_seafloor_paths_are_as_loud_as_the_field_says(ice):
    """:func:`.heardagain.seafloor_path_excess_db` against the picker: jumps at
    ranges and in directions the bound was not made at, 7 m deep, in quiet
    water; each seafloor path picked is no louder against its jump's first
    arrival than the bound (1.5 dB for the pick's timing and the ranges
    between), nor much quieter (its first pair within 4 dB on average: a
    loose bound takes jumps for seafloor paths). The two ice models' bounds
    differ by more than 3 dB somewhere from 10 to 30 m off."""
    media = {name: Medium.default(ice=name) for name in ("fluid", "elastic")}
    medium, depth = media[ice], 7.0
    ranges = np.array([7.0, 13.0, 22.0, 33.0])
    n = ranges.size
    azimuth, normal = 0.3, np.deg2rad(60.0)
    events = {"t_s": 0.05 + 0.2 * np.arange(n), "iter": np.zeros(n), "id1": np.zeros(n),
              "id2": np.ones(n), "x_m": ranges * np.cos(azimuth),
              "y_m": ranges * np.sin(azimuth), "length_m": np.full(n, 0.55),
              "nx": np.full(n, np.cos(normal)), "ny": np.full(n, np.sin(normal)),
              "opening_m": np.full(n, 5e-5), "energy_j": np.ones(n)}
    record = add_noise(synthesize(events, medium, (0.0, 0.0, depth), fs_hz=FS,
                                  duration_s=events["t_s"][-1] + 0.3, progress=False),
                       AmbientNoise(50.0, "flat", seed=2))
    picks = pick_record(record)
    grid = (2.0, 10.0, 20.0, 30.0, 40.0)
    bound = {name: seafloor_path_excess_db(m, (depth,), grid, 3, FS)[0]
             for name, m in media.items()}
    first, _ = first_arrival(medium, ranges, depth)
    paths = water_leg_times(medium, ranges, depth, 3)
    slack = []
    for k in range(n):
        t0 = events["t_s"][k]
        own = np.argmin(np.abs(picks.time_s - t0 - first[k]))
        assert abs(picks.time_s[own] - t0 - first[k]) < 1e-3
        for p in range(6):
            i = np.argmin(np.abs(picks.time_s - t0 - paths[p, k]))
            if abs(picks.time_s[i] - t0 - paths[p, k]) < 1e-3:
                level = picks.snr_db[i] - picks.snr_db[own]
                limit = np.interp(ranges[k], grid, bound[ice][p // 2])
                assert level <= limit + 1.5
                if p < 2:
                    slack.append(limit - level)
    assert len(slack) >= n and np.mean(slack) < 4.0
    assert np.abs(bound["fluid"] - bound["elastic"])[0, 1:4].max() > 3.0


def test_a_source_of_a_located_jumps_burst_lies_in_its_error_ellipse_not_its_widest_circle():
    """A jump placed from a line of hydrophones is known to 1 m along the
    line and 4 m across it: the earlier source of later seafloor paths may be
    it only within that ellipse (3σ), grown by how far the crack ran."""
    turn = np.deg2rad(30.0)
    rotation = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    covariance = rotation @ np.diag([1.0, 16.0]) @ rotation.T
    across, along = rotation[:, 1], rotation[:, 0]
    offsets = np.array([11.5 * across, 12.5 * across, 2.9 * along, 3.1 * along, 11.5 * along])
    assert inside_ellipse(offsets[:, 0], offsets[:, 1], covariance, 3.0).tolist() == [
        True, False, True, False, False]
    # grown by 6 m: 3 √(1 + 4) = 6.7 m along, 3 √(16 + 4) = 13.4 m across
    assert inside_ellipse(offsets[:, 0], offsets[:, 1], covariance, 3.0, 6.0).tolist() == [
        True, True, True, True, False]
    # no error: the circle of the crack's run alone
    assert inside_ellipse(np.array([4.9, 5.1]), np.zeros(2), np.zeros((2, 2)), 3.0,
                          5.0).tolist() == [True, False]


def test_three_picks_whose_amplitudes_disagree_are_let_go_with_the_reason():
    """Three picks leave a location no time to check it with: where its
    channels' amplitudes, each corrected for the field from the place found,
    disagree by more than one jump's do, the jump is let go, and says why.
    One channel 100 times too loud for the last third of the record (its
    noise level, a median, stays the rest's) makes every jump there
    disagree by about 0.9 in log₁₀; before it, and in the record as made,
    none is let go."""
    events = separated_jumps(8, 0.55, seed=3)
    record = noisy_record(events, ARRAYS["three, mixed depths"])
    loud = record.p_pa.copy()
    loud[0, record.t_s >= 0.9] *= 100.0
    skewed = replace(record, p_pa=loud)
    as_made = catalogue(record, Medium.default(), region=FLOE, progress=False)
    checked = catalogue(skewed, Medium.default(), region=FLOE, progress=False)
    unchecked = catalogue(skewed, Medium.default(), region=FLOE, progress=False,
                          sizes=SizeModel(max_scatter_log10=None))
    disagree = [r for r in checked.location.unlocated["reason"] if "amplitudes" in r]
    late = unchecked.events["t0_s"] >= 0.85
    assert not any("amplitudes" in r for r in as_made.location.unlocated["reason"])
    limit = SizeModel().max_scatter_log10
    assert np.all(as_made.events["size_scatter_log10"] <= limit)
    assert late.sum() >= 2 and np.all(unchecked.events["size_scatter_log10"][late] > limit)
    assert len(disagree) == late.sum()
    np.testing.assert_array_equal(checked.events["t0_s"], unchecked.events["t0_s"][~late])
    assert checked.location.meta["located"] == checked.events["t0_s"].size


def test_sizes_track_the_opening_times_length():
    """Jumps whose openings span a factor of ten: L·D₀ read from the record
    follows the true one, with a slope within 0.2 of one in log–log and a
    scatter of at most 0.15 in log₁₀ (a factor 1.4), and no bias beyond 0.1."""
    medium = Medium.default()
    rng = np.random.default_rng(9)
    opening = 10 ** rng.uniform(-4.6, -3.6, 12)
    events = separated_jumps(12, 0.55, seed=9, opening_m=opening)
    record = noisy_record(events)
    location = locate(record, medium, region=FLOE, progress=False)
    sizes = event_sizes(record, location, medium, SizeModel(jump_length_m=0.55))
    matches = match_breaks(location.located, events)
    i, j = matches["located_index"], matches["break_index"]
    assert j.size >= 11
    true = np.log10(events["length_m"][j] * events["opening_m"][j])
    read = np.log10(sizes["opening_length_m2"][i])
    slope = np.polyfit(true, read, 1)[0]
    assert abs(slope - 1) < 0.2
    assert np.std(read - true) < 0.15 and abs(np.median(read - true)) < 0.1
    assert np.all(np.diff(sizes["magnitude"][i][np.argsort(true)][[0, -1]]) > 0)


@pytest.mark.parametrize("survey_seed", [1, 3])
def test_hydrophones_surveyed_a_metre_off_are_located_with_ellipses_that_say_so(survey_seed):
    """The hydrophones' positions known to 1 m (each off by a normal draw of
    1 m): with that error given, every jump is located and at least 90 % lie
    inside their 95 % ellipses (taken as exact, the positions leave 58 % and
    36 % inside with these draws)."""
    medium = Medium.default()
    events = separated_jumps(12, 0.55, seed=9)
    record = noisy_record(events)
    surveyed = EDGES.copy()
    surveyed[:, :2] += np.random.default_rng(survey_seed).normal(0.0, 1.0, (4, 2))
    off = Record(t_s=record.t_s, p_pa=record.p_pa, fs_hz=FS, hydrophones_xyz_m=surveyed)
    location = locate(off, medium, region=FLOE, progress=False,
                      locator=Locator(position_sigma_m=1.0))
    comparison = catalogue_comparison(location.located, events, medium)
    assert comparison["all"]["located"] == 12 and comparison["false_events"] == 0
    assert comparison["in_95_ellipse"] >= 0.9


def test_a_record_stamped_in_unix_time_locates_as_one_stamped_from_zero():
    """A field record's clock may read 1.7e9 s: the same jumps are located at
    the same places (within 1 mm) and times (within 1 µs)."""
    medium = Medium.default()
    events = separated_jumps(6, 0.55, seed=4)
    record = noisy_record(events)
    epoch = 1.7e9
    stamped = Record(t_s=record.t_s + epoch, p_pa=record.p_pa, fs_hz=FS,
                     hydrophones_xyz_m=EDGES)
    here = locate(record, medium, region=FLOE, progress=False).located
    there = locate(stamped, medium, region=FLOE, progress=False).located
    assert here["t0_s"].size == there["t0_s"].size == 6
    assert np.allclose(there["x_m"], here["x_m"], atol=1e-3)
    assert np.allclose(there["y_m"], here["y_m"], atol=1e-3)
    assert np.allclose(there["t0_s"] - epoch, here["t0_s"], atol=1e-6)


def test_a_hydrophone_whose_gain_is_off_shows_in_its_station_correction():
    """One hydrophone of four recording ten times the pressure (+1 in log₁₀
    of what it reads): its station correction says so, within 0.3, and the
    others' stay within 0.25 of nought, as all four do at the right gain."""
    medium = Medium.default()
    events = separated_jumps(12, 0.55, seed=9)
    record = noisy_record(events)
    for gain, expected in ((1.0, np.zeros(4)), (10.0, np.array([0.0, 0.0, 1.0, 0.0]))):
        p_pa = record.p_pa.copy()
        p_pa[2] *= gain
        off = Record(t_s=record.t_s, p_pa=p_pa, fs_hz=FS, hydrophones_xyz_m=EDGES)
        location = locate(off, medium, region=FLOE, progress=False)
        _, log_sizes = event_sizes(off, location, medium, SizeModel(jump_length_m=0.55),
                                   return_channels=True)
        corrections = station_corrections(log_sizes)
        assert np.all(np.abs(corrections - expected) < np.where(expected > 0, 0.3, 0.25))


def test_a_channel_too_weak_to_trigger_is_picked_where_the_others_place_the_jump():
    """Six jumps 150 ms apart, four hydrophones, one of them at a tenth of
    its gain (20 dB less): there most first arrivals rise less than the
    trigger's 10 dB above the noise, and without guided picks at most two
    jumps are heard on four channels. The other three channels place each
    jump; the weak channel, picked in the window that predicts (6 dB above
    the noise suffice), locates at least five of the six, none false, each
    guided pick within three of its standard errors of the true first
    arrival."""
    medium = Medium.default()
    events = separated_jumps(6, 0.55, seed=11)
    clean = synthesize(events, medium, EDGES, fs_hz=FS, duration_s=events["t_s"][-1] + 0.3,
                       progress=False)
    p_pa = clean.p_pa.copy()
    p_pa[3] *= 0.1
    record = add_noise(Record(t_s=clean.t_s, p_pa=p_pa, fs_hz=FS, hydrophones_xyz_m=EDGES),
                       NOISE)
    unguided = locate(record, medium, region=FLOE, progress=False,
                      locator=Locator(guided=False))
    assert unguided.meta["located"] <= 2 and not unguided.picks.guided.any()
    location = locate(record, medium, region=FLOE, progress=False)
    comparison = catalogue_comparison(location.located, events, medium)
    assert comparison["located_events"] >= 5 and comparison["false_events"] == 0
    picks = location.picks
    guided = np.flatnonzero(picks.guided)
    assert location.meta["guided_picks_in_located_jumps"] >= 3
    assert np.all(picks.channel[guided] == 3) and np.all(picks.snr_db[guided] < 10.0)
    x, y = first_sound_points(events, medium)
    arrival = events["t_s"] + first_arrival(medium, np.hypot(x - EDGES[3, 0], y - EDGES[3, 1]),
                                            EDGES[3, 2])[0]
    for pick in guided:
        assert np.abs(picks.time_s[pick] - arrival).min() <= 3 * picks.sigma_s[pick]


def test_noise_alone_triggers_nothing():
    """The thresholds come from the record's own noise: 10 s of it, flat or
    shaped, give no pick at all."""
    for spectrum in ("flat", "knudsen"):
        silence = Record(t_s=np.arange(int(10 * FS)) / FS, p_pa=np.zeros((4, int(10 * FS))),
                         fs_hz=FS, hydrophones_xyz_m=EDGES)
        picks = pick_record(add_noise(silence, AmbientNoise(70.0, spectrum, seed=8)))
        assert len(picks) == 0


def test_a_record_sampled_faster_is_heard_in_the_band_of_one_at_20_khz():
    """At 48 kHz flat noise fills 1–19 kHz where a 20 kHz record holds
    1–8 kHz; the picker low-passes it to 8 kHz and locates the ten jumps as
    from the same jumps at 20 kHz (through its high-pass alone it located
    five of ten in 90 dB)."""
    events = separated_jumps(10, 0.55, seed=11)
    loud = AmbientNoise(90.0, "flat", seed=5)
    for fs in (20000.0, 48000.0):
        clean = synthesize(events, Medium.default(), EDGES, fs_hz=fs,
                           duration_s=events["t_s"][-1] + 0.3, progress=False)
        found = locate(add_noise(clean, loud), Medium.default(), region=FLOE,
                       progress=False).located
        comparison = catalogue_comparison(found, events, Medium.default())
        assert comparison["all"]["located"] == 10 and comparison["false_events"] == 0
    with pytest.raises(ValueError, match="Picker.lowpass_hz"):
        Picker(lowpass_hz=500.0)


def test_aic_picks_a_change_of_variance_to_a_sample():
    rng = np.random.default_rng(6)
    for onset in (120, 157, 301):
        x = rng.normal(0, 1.0, 400)
        x[onset:] += rng.normal(0, 8.0, 400 - onset)
        picked, sigma = aic_pick(x, noise=1.0)
        assert abs(picked - onset) <= 2 and 0.5 <= sigma <= 3


def test_a_jump_in_the_sound_of_a_burst_is_picked():
    """Six jumps of the 30 m floe's record (its breaks 9-14, the times less
    0.95 s): a burst of four within 3 ms, then two 7.5 and 9.3 ms after it,
    heard at the hydrophone off the south edge in elastic ice, 80 dB of flat
    noise. The burst is picked, and so is the fifth jump in its sound, within
    three of its standard errors of its first arrival: AIC, on a window that
    reaches back into the burst's sound, first splits it where that sound
    began, where nothing rises, and looks again after it
    (``Picker.aic_again``, on in the catalogue's picker)."""
    n = 6
    events = {"t_s": np.array([0.01515, 0.016469, 0.016774, 0.018195, 0.025705, 0.027532]),
              "x_m": np.array([13.084, 13.463, 13.245, 12.860, 13.985, 14.594]),
              "y_m": np.array([13.999, 14.159, 14.106, 13.907, 14.229, 14.038]),
              "length_m": np.array([0.503, 0.424, 0.401, 0.515, 0.497, 0.389]),
              "opening_m": np.array([10.1, 7.4, 5.7, 9.9, 9.6, 7.4]) * 1e-5,
              "nx": np.array([0.083, 0.368, 0.698, -0.787, 0.301, 0.771]),
              "ny": np.array([0.997, 0.930, -0.716, 0.617, 0.954, 0.637]),
              "iter": np.arange(n, dtype=float), "id1": np.arange(n, dtype=float),
              "id2": np.arange(n) + 1.0, "energy_j": np.ones(n)}
    medium, hydrophone = Medium.default(ice="elastic"), np.array([15.0, -1.75, 5.0])
    clean = synthesize(events, medium, hydrophone, fs_hz=FS, duration_s=0.08, progress=False)
    x, y = first_sound_points(events, medium)
    arrival = events["t_s"] + first_arrival(medium, np.hypot(x - hydrophone[0],
                                                             y - hydrophone[1]),
                                            hydrophone[2])[0]
    for seed in (1, 2, 3):
        record = add_noise(clean, AmbientNoise(80.0, "flat", seed=seed))
        picks = pick_record(record, CATALOGUE_PICKER)
        for jump in (0, 4):
            gap = np.abs(picks.time_s - arrival[jump]) / picks.sigma_s
            assert gap.min() <= 3.0
        # without looking again, the trigger of the fifth jump is dropped
        once = pick_record(record, Picker())
        assert np.all(np.abs(once.time_s - arrival[4]) / once.sigma_s > 3.0)


@pytest.mark.parametrize("hydrophones, message", [
    (EDGES[0], "one channel; locating needs at least 3"),
    (EDGES[:2], "2 hydrophone\\(s\\); locating needs at least 3"),
])
def test_too_few_hydrophones_are_refused(hydrophones, message):
    events = separated_jumps(1, 0.3, seed=1)
    record = synthesize(events, Medium.default(), hydrophones, fs_hz=4000.0, window_s=0.05,
                        progress=False)
    with pytest.raises(ValueError, match=message):
        locate(record, Medium.default())


def test_record_without_positions_or_with_a_hydrophone_out_of_the_water_is_refused():
    blank = Record(t_s=np.arange(100) / FS, p_pa=np.zeros((4, 100)), fs_hz=FS)
    with pytest.raises(ValueError, match="no hydrophones_xyz_m"):
        locate(blank, Medium.default())
    blank.hydrophones_xyz_m = EDGES * [1, 1, 8]  # 40 m deep: below the seafloor
    with pytest.raises(ValueError, match="hydrophone 0: receiver depth 40.0 m is not in the "
                                         "water"):
        locate(blank, Medium.default())


def test_locator_settings_are_checked():
    with pytest.raises(ValueError, match="Locator.min_channels"):
        Locator(min_channels=2)
    with pytest.raises(ValueError, match="Locator.burst_s"):
        Locator(burst_s=0.0)
    with pytest.raises(ValueError, match="Locator.candidates"):
        Locator(candidates=0)
    with pytest.raises(ValueError, match="Locator.position_sigma_m"):
        Locator(position_sigma_m=-0.5)
    with pytest.raises(ValueError, match="Picker.guided_noise_db"):
        Picker(guided_noise_db=-3.0)


def _floe_run(folder, events, history=True):
    header = ",".join(["t_s", "iter", "id1", "id2", "x_m", "y_m", "length_m", "nx", "ny",
                       "opening_m", "energy_j"])
    rows = np.column_stack([events[k] for k in header.split(",")])
    np.savetxt(folder / "breaks.csv", rows, delimiter=",", header=header, comments="")
    # The ice the records of these tests crossed (Medium.default()'s).
    (folder / "run.json").write_text(json.dumps({"floe_size_m": 30.0, "notch_m": 10.0,
                                                 "notch_tip_m": [10.0, 15.0],
                                                 "ice_thickness_m": 1.75,
                                                 "parameters": {"ice": "fluid"}}))
    if history:
        t = np.linspace(0.0, events["t_s"][-1] + 0.3, 200)
        force = np.interp(t, [0, 0.4, 1.0, t[-1]], [0, 1e6, 3e5, 1e5])
        np.savetxt(folder / "history.csv", np.column_stack([t, force]), delimiter=",",
                   header="t_s,jack_force_n", comments="")


def test_locate_command_writes_the_catalogue_its_statistics_and_the_crack_front(tmp_path):
    events = separated_jumps(12, 0.55, seed=7, spacing_s=0.1)
    write_record(noisy_record(events), tmp_path)
    _floe_run(tmp_path, events)
    out = tmp_path / "where"
    assert cli.main(["locate", str(tmp_path), "--out", str(out), "--position-error", "0.2",
                     "--max-scatter", "none"]) == 0
    lines = (out / "catalogue.csv").read_text().splitlines()
    header = lines[0].split(",")
    for column in ("t0_s", "x_m", "y_m", "sx_m", "sy_m", "channels", "residual_s", "snr_db",
                   "source_level_db", "magnitude"):
        assert column in header
    assert len(lines) == 13
    meta = json.loads((out / "locate.json").read_text())
    for part in ("record", "breaks"):
        stats = meta["statistics"][part]
        assert {"events", "mc", "b", "b_lo", "b_hi"} <= set(stats)
        assert set(stats["windows"]) == {"before_peak", "peak_to_half_post_peak",
                                         "after_half_post_peak"}
        assert sum(w["events"] for w in stats["windows"].values()) == stats["events"]
    assert meta["statistics"]["breaks"]["events"] == 12
    assert meta["settings"]["locator"]["position_sigma_m"] == 0.2
    assert meta["settings"]["sizes"]["max_scatter_log10"] is None
    assert len(meta["station_corrections_log10"]) == 4
    assert "speed_m_s" in meta["crack_front"]
    assert meta["comparison_with_breaks"]["all"]["located"] == 12
    assert (out / "crack_front.csv").read_text().startswith("t_s,tip_x_m,tip_y_m")
    for figure in ("catalogue.png", "magnitude_frequency.png", "b_value.png"):
        assert (out / "figures" / figure).stat().st_size > 20000


def test_locate_command_refuses_bad_records_and_writes_nothing(tmp_path):
    # Channels that do not match the hydrophones.
    record = noisy_record(separated_jumps(2, 0.55, seed=2))
    record.hydrophones_xyz_m = record.hydrophones_xyz_m[:3]
    write_record(record, tmp_path / "mismatch")
    with pytest.raises(SystemExit, match=r"mismatch/pressure.npz: hydrophones_xyz_m has 3 "
                                         r"row\(s\), the record 4 channel\(s\)"):
        cli.main(["locate", str(tmp_path / "mismatch"), "--out", str(tmp_path / "o1")])
    assert not (tmp_path / "o1").exists()
    # A record of noise alone: no catalogue to make.
    silence = Record(t_s=np.arange(int(FS)) / FS, p_pa=np.zeros((4, int(FS))), fs_hz=FS,
                     hydrophones_xyz_m=EDGES)
    write_record(add_noise(silence, NOISE), tmp_path / "quiet")
    with pytest.raises(SystemExit, match=r"quiet/pressure.npz: no crack jump located"):
        cli.main(["locate", str(tmp_path / "quiet"), "--out", str(tmp_path / "o2")])
    assert not (tmp_path / "o2").exists()
    with pytest.raises(SystemExit, match="no such record"):
        cli.main(["locate", str(tmp_path / "nothing"), "--out", str(tmp_path / "o3")])
    with pytest.raises(SystemExit, match="no such file"):
        cli.main(["locate", str(tmp_path / "quiet"), "--out", str(tmp_path / "o4"),
                  "--medium-from", str(tmp_path / "run.json")])
    with pytest.raises(SystemExit):
        cli.main(["locate", str(tmp_path / "quiet"), "--out", str(tmp_path / "o5"),
                  "--position-error", "-1"])
    with pytest.raises(SystemExit):
        cli.main(["locate", str(tmp_path / "quiet"), "--out", str(tmp_path / "o6"),
                  "--max-scatter", "0"])
    assert not any((tmp_path / f"o{i}").exists() for i in range(1, 7))


def test_max_scatter_is_a_positive_number_or_none_and_says_so(tmp_path, capsys):
    for value in ("abc", "-1"):
        with pytest.raises(SystemExit):
            cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o"),
                      "--max-scatter", value])
        assert f"must be a positive number or none, got '{value}'" in capsys.readouterr().err


def _medium_heard_in(tmp_path, monkeypatch, meta, run, options=()):
    """The medium locate would hear a silent record of ``meta`` in, beside
    ``run`` (None: no run.json), stopped before it locates."""
    np.savez(tmp_path / "pressure.npz", t_s=np.arange(2000) / FS, p_pa=np.zeros((4, 2000)),
             fs_hz=np.float64(FS), hydrophones_xyz_m=EDGES, meta_json=np.array(json.dumps(meta)))
    if run is not None:
        (tmp_path / "run.json").write_text(json.dumps(run))
    seen = {}

    def stop(record, medium, **settings):
        seen["medium"] = medium
        raise ValueError("stopped before locating")

    monkeypatch.setattr(cli, "catalogue", stop)
    with pytest.raises(SystemExit, match="stopped before locating"):
        cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o"), *options])
    return seen["medium"]


@pytest.mark.parametrize("record_ice, run_ice, option, heard_in", [
    ("fluid", "elastic", [], "fluid"), ("elastic", "fluid", [], "elastic"),
    (None, "elastic", [], "elastic"), (None, None, [], "elastic"),
    (None, "elastic", ["--ice", "fluid"], "fluid"), ("fluid", None, ["--ice", "fluid"], "fluid")])
def test_a_record_is_located_in_the_ice_it_was_made_in(tmp_path, monkeypatch, record_ice,
                                                        run_ice, option, heard_in):
    """A synthetic record says its ice (synth --ice): its picks' sizes and seafloor
    paths are those of that ice, whatever the floe run chose; a field record
    (no ice said) is heard in the one --ice names, else the run's."""
    meta = {} if record_ice is None else {"ice": record_ice}
    run = {"floe_size_m": 30.0} | ({} if run_ice is None else {"parameters": {"ice": run_ice}})
    medium = _medium_heard_in(tmp_path, monkeypatch, meta, run, option)
    assert medium.elastic == (heard_in == "elastic")


@pytest.mark.parametrize("option, heard_in", [([], "elastic"), (["--ice", "fluid"], "fluid")])
def test_a_field_record_without_a_run_is_heard_in_the_default_ice_or_the_one_named(
        tmp_path, monkeypatch, option, heard_in):
    """No metadata, no run.json: the default ice (elastic), as synth's, or --ice's."""
    medium = _medium_heard_in(tmp_path, monkeypatch, {}, None, option)
    assert medium.elastic == (heard_in == "elastic")


@pytest.mark.parametrize("record_depth, option, heard_at", [
    (50.0, [], 50.0), (None, [], 30.0), (None, ["--seafloor-depth", "45"], 45.0),
    (50.0, ["--seafloor-depth", "45"], 45.0)])
def test_a_record_is_located_over_its_own_seafloor(tmp_path, monkeypatch, record_depth, option,
                                                   heard_at):
    """synth --seafloor-depth writes the stack into the record; locate hears it
    there (or where --seafloor-depth says), else at the paper's 30 m."""
    medium = Medium.default(total_depth_m=record_depth or 30.0)
    meta = {} if record_depth is None else {"medium": asdict(medium)}
    heard = _medium_heard_in(tmp_path, monkeypatch, meta, {"floe_size_m": 30.0}, option)
    assert heard.seabed_m == pytest.approx(heard_at)


def _bad(**change):
    arrays = {"t_s": np.arange(2000) / FS, "p_pa": np.zeros((4, 2000)), "fs_hz": np.float64(FS),
              "hydrophones_xyz_m": EDGES}
    arrays["p_pa"][1, 500] = np.nan if change.pop("nan", False) else 0.0
    return dict(arrays, **change)


@pytest.mark.parametrize("arrays, message", [
    (_bad(nan=True), r"p_pa has values that are not finite \(channel 1\)"),
    (_bad(t_s=np.arange(1990) / FS), "t_s has 1990 times for 2000 samples"),
    (_bad(fs_hz=np.float64(-FS)), "fs_hz must be a positive number, got -20000.0"),
    (_bad(fs_hz=np.float64(FS / 2)), "fs_hz = 10000 Hz does not match t_s, which is sampled "
                                     "at 20000 Hz"),
    (_bad(t_s=np.r_[np.arange(1000), np.arange(1001, 2001)] / FS), "t_s is not uniformly sampled"),
    (_bad(p_pa=np.zeros((4, 2000, 1))), r"p_pa must be \(samples,\) or \(channels, samples\)"),
    (_bad(p_pa=np.zeros((4, 0)), t_s=np.zeros(0)), "p_pa has no samples"),
    (_bad(meta_json=np.array("not json{")), r"meta_json is not JSON \(Expecting value"),
    (_bad(meta_json=np.array("[1, 2]")), "meta_json must be a JSON object, got list"),
], ids=["nan", "t_s short", "fs negative", "fs not t_s's", "t_s uneven", "3-D", "empty",
        "meta not JSON", "meta a list"])
def test_a_record_that_is_not_one_is_refused_by_name_and_nothing_written(tmp_path, arrays,
                                                                          message):
    np.savez(tmp_path / "pressure.npz", **arrays)
    with pytest.raises(SystemExit, match="pressure.npz: " + message):
        cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o")])
    assert not (tmp_path / "o").exists()


def test_locate_hears_a_record_in_the_ice_it_names_and_refuses_another(tmp_path):
    """A synthetic record says which ice its sound crossed; --ice, for a field
    record that does not, may not contradict it."""
    write_record(noisy_record(separated_jumps(2, 0.55, seed=7, spacing_s=0.1)), tmp_path)
    with pytest.raises(SystemExit, match=r"pressure.npz was made in fluid ice \(its metadata\), "
                                         r"not the --ice elastic given"):
        cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o"), "--ice", "elastic"])
    assert not (tmp_path / "o").exists()


def _picks_of(channel, time_s, snr_db, channels, duration_s=0.3):
    """Picks at the given times (in time order), each 0.2 ms in error, rising
    ``snr_db`` out of silence; a record that held nothing else."""
    from icefrac_acoustics.detect import Picks
    n = int(duration_s * FS)
    order = np.argsort(time_s)
    snr = np.asarray(snr_db, dtype=float)[order]
    return Picks(channel=np.asarray(channel)[order], time_s=np.asarray(time_s)[order],
                 sigma_s=np.full(len(time_s), 2e-4), snr_db=snr, rise_db=snr,
                 noise_pa2=np.ones(channels),
                 level_db=np.zeros((channels, n), dtype=np.float32), t_first_s=0.0,
                 fs_hz=FS, sta_samples=40, filtered_pa=np.zeros((channels, n)))


def _locate_picks(monkeypatch, picks, medium, hydrophones=EDGES):
    """``locate`` on a silent 0.3 s record of ``hydrophones`` (default: the
    edge array) whose picks are ``picks``."""
    monkeypatch.setattr(sys.modules["icefrac_acoustics.locate"], "pick_record",
                        lambda record, picker: picks)
    n = int(0.3 * FS)
    record = Record(t_s=np.arange(n) / FS, p_pa=np.zeros((len(hydrophones), n)), fs_hz=FS,
                    hydrophones_xyz_m=hydrophones)
    return locate(record, medium, region=FLOE, progress=False)


@pytest.mark.parametrize("ice", ["fluid", "elastic"])
def test_three_picks_that_place_no_source_are_not_a_location(monkeypatch, ice):
    """Three hydrophones around the floe, and on each a pick at times that no
    source fits exactly (those of a false event of the floe's 90 dB record):
    the least squares stops by hydrophone 0, where the three travel times'
    gradients are nearly parallel, with a standard error of hundreds of
    kilometres. That is no location: nothing is located, and the reason
    says so."""
    three = np.array([[-2.0, 5.0, 5.0], [32.0, 8.0, 9.0], [14.0, 33.0, 14.0]])
    picks = _picks_of([0, 1, 2], [0.0786, 0.0941, 0.0965], [15.0, 19.0, 27.0], channels=3)
    location = _locate_picks(monkeypatch, picks, Medium.default(ice=ice), three)
    assert location.located["t0_s"].size == 0
    assert any(reason.startswith("its picks on 3 channels do not place it")
               and "wider than the search region" in reason
               for reason in location.unlocated["reason"])


@pytest.mark.parametrize("seafloor_db", [20.0, 50.0])
def test_seafloor_paths_on_two_channels_do_not_join_a_later_jump(monkeypatch, seafloor_db):
    """A jump heard on all four channels of the edge array; its first pair of
    seafloor paths picked on two of them, where a source across the floe
    would send its first arrivals, which come on the other two. The two
    seafloor paths fit the located jump's prediction, and are no louder than
    the field lets them be (20 dB, against 35 of the first arrivals): they
    are that jump heard again, and the two other picks are not made into a
    jump with them. As loud as no seafloor path can be (50 dB), they are
    first arrivals, and the four picks are located as a second jump where
    its source was."""
    from icefrac_acoustics.traveltime import ArrayTravelTimes
    from scipy import optimize
    medium = Medium.default()
    model = ArrayTravelTimes(medium, EDGES, 60.0)
    t0, x, y = 0.05, 12.0, 16.0
    first = t0 + model(x, y)
    ranges = np.hypot(x - EDGES[:, 0], y - EDGES[:, 1])
    seafloor = t0 + np.array([water_leg_times(medium, r, z, 3)[0]
                              for r, z in zip(ranges, EDGES[:, 2])])
    # The source whose first arrivals on channels 0 and 1 are those paths.
    y_f = 6.0
    x_f = optimize.brentq(lambda u: np.subtract(*model(u, y_f)[:2])
                          - (seafloor[0] - seafloor[1]), 1.0, 29.0)
    t0_f = seafloor[0] - model(x_f, y_f)[0]
    second = t0_f + model(x_f, y_f)
    picks = _picks_of([0, 1, 2, 3, 0, 1, 2, 3],
                      np.r_[first, seafloor[:2], second[2:]],
                      [35.0] * 4 + [seafloor_db] * 2 + [35.0] * 2, channels=4)
    location = _locate_picks(monkeypatch, picks, medium)
    found = location.located
    if seafloor_db < 30.0:
        assert found["t0_s"].size == 1
        assert np.hypot(found["x_m"][0] - x, found["y_m"][0] - y) < 0.1
        state = location.pick_state[np.isin(picks.time_s, seafloor[:2])]
        assert [PICK_STATES[k] for k in state] == ["heard again"] * 2
    else:
        assert found["t0_s"].size == 2
        assert np.hypot(found["x_m"][1] - x_f, found["y_m"][1] - y_f) < 0.1


@pytest.mark.parametrize("own_paths_heard", [False, True])
def test_a_jump_where_seafloor_paths_come_is_located_when_its_own_follow(monkeypatch,
                                                                        own_paths_heard):
    """A jump at the middle of the edge array is heard on its four channels
    at one time, and so is its first pair of seafloor paths: the four picks
    of those paths fit, to the microsecond, a second jump at the same place
    heard where they come. With nothing after them they are the first
    jump heard again, and one jump is located. When that second jump's own
    seafloor paths are picked too, on every channel, the picks are that
    jump, and it is located, its seafloor paths heard again."""
    medium = Medium.default()
    t0, x, y = 0.05, 15.0, 15.0
    first, _ = first_arrival(medium, np.hypot(x - EDGES[:, 0], y - EDGES[:, 1]), EDGES[0, 2])
    path = water_leg_times(medium, np.hypot(x - EDGES[:, 0], y - EDGES[:, 1]),
                           EDGES[0, 2], 3)[0]
    t0_second = t0 + path[0] - first[0]
    times = [t0 + first, t0 + path]
    if own_paths_heard:
        times.append(t0_second + path)
    picks = _picks_of(list(range(4)) * len(times), np.concatenate(times),
                      [35.0] * 4 + [24.0] * 4 + [13.0] * (4 * len(times) - 8), channels=4)
    location = _locate_picks(monkeypatch, picks, medium)
    found = location.located
    assert found["t0_s"].size == 1 + own_paths_heard
    assert np.all(np.hypot(found["x_m"] - x, found["y_m"] - y) < 0.5)
    assert np.allclose(found["t0_s"], [t0, t0_second][:found["t0_s"].size], atol=2e-4)
    last = np.isin(picks.time_s, times[-1])
    assert [PICK_STATES[k] for k in location.pick_state[last]] == ["heard again"] * 4
