"""Crack jumps detected and located from synthetic multichannel records."""
import json

import numpy as np
import pytest

from icefrac_acoustics import Medium, cli, synthesize
from icefrac_acoustics.compare import error_to_first_sound, match_breaks
from icefrac_acoustics.detect import aic_pick, pick_record
from icefrac_acoustics.locate import locate
from icefrac_acoustics.noise import AmbientNoise, add_noise
from icefrac_acoustics.output import write_record
from icefrac_acoustics.synthesis import Record

# Four hydrophones 1.75 m off the middle of each side of a 30 m floe, 5 m deep.
ARRAY = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 5.0],
                  [15.0, -1.75, 5.0]])
FLOE = (0.0, 30.0, 0.0, 30.0)
FS = 20000.0
NOISE = AmbientNoise(75.0, "knudsen", seed=5)  # at 1 kHz: rougher than sea state 6


def separated_jumps(n, length_m, seed, spacing_s=0.25):
    """``n`` jumps anywhere on the floe but near its edges, ``spacing_s``
    apart (their reverberation has died), random directions, opening at the
    paper's breaking strain."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n)
    length = np.full(n, float(length_m))
    return {"t_s": 0.05 + spacing_s * np.arange(n) + rng.uniform(0, 0.05, n),
            "iter": np.arange(n, dtype=float), "id1": np.arange(n, dtype=float),
            "id2": np.arange(n) + 1.0, "x_m": rng.uniform(4, 26, n),
            "y_m": rng.uniform(4, 26, n), "length_m": length, "nx": np.cos(angle),
            "ny": np.sin(angle), "opening_m": 9.6e-5 * length, "energy_j": np.ones(n)}


def noisy_record(events, hydrophones=ARRAY):
    clean = synthesize(events, Medium.default(), hydrophones, fs_hz=FS,
                       duration_s=events["t_s"][-1] + 0.3, progress=False)
    return add_noise(clean, NOISE)


def test_short_jumps_are_detected_and_located_to_a_few_decimetres():
    """16 jumps of 0.3 m, four hydrophones, noise: at least 15 located, none
    where there was no jump (the seafloor paths of each are recognised), a
    median error of at most 0.3 m, and the errors as large as the standard
    errors say."""
    events = separated_jumps(16, 0.3, seed=2)
    location = locate(noisy_record(events), Medium.default(), region=FLOE)
    found = location.located
    matches = match_breaks(found, events)
    assert matches["break_index"].size >= 15
    assert found["t0_s"].size == matches["break_index"].size  # nothing made up
    assert np.median(matches["error_m"]) < 0.3
    assert np.all(found["channels"] == 4) and np.all(found["snr_db"] > 10)
    sigma = np.hypot(found["sx_m"], found["sy_m"])[matches["located_index"]]
    assert np.mean(matches["error_m"] < 3 * sigma) >= 0.9
    assert np.median(np.abs(matches["dt_s"])) < 2e-4  # origin times to 0.2 ms


def test_metre_long_jumps_are_located_where_their_first_sound_comes_from():
    """A jump's sound starts at its start, and the synthetic source delays it
    by L cosΦ/2c against the midpoint with the water's speed c (the paper's
    eq. 8), which a first arrival through the ice (slowness ≈ 1/α₁) reads as
    a source (α₁/c) L/2 behind the midpoint: the located jumps sit there,
    within 0.3 m, and about a metre from the midpoints."""
    medium = Medium.default()
    events = separated_jumps(10, 1.2, seed=3)
    location = locate(noisy_record(events), medium, region=FLOE)
    matches = match_breaks(location.located, events)
    assert matches["break_index"].size >= 9
    apparent = error_to_first_sound(location.located, events, matches, medium)
    assert np.median(apparent) < 0.3
    assert 0.7 < np.median(matches["error_m"]) < 1.5


@pytest.mark.parametrize("delay_s, distance_m", [(1e-3, (1.0, 3.0)), (3e-3, (4.0, 8.0))])
def test_a_jump_right_after_another_gets_no_made_up_position(delay_s, distance_m):
    """Pairs of jumps (a burst: the second 1 or 3 ms after the first, a few
    metres off, as a crack running at 1–3 km/s): the first of each pair is
    located, and whatever is located lies within 0.5 m of a jump of its pair;
    the second, whose onsets are lost in the first's, is left out."""
    rng = np.random.default_rng(4)
    first = separated_jumps(8, 0.3, seed=4)
    angle, distance = rng.uniform(0, 2 * np.pi, 8), rng.uniform(*distance_m, 8)
    second = dict(first, t_s=first["t_s"] + delay_s, x_m=first["x_m"] + distance * np.cos(angle),
                  y_m=first["y_m"] + distance * np.sin(angle))
    events = {k: np.column_stack([first[k], second[k]]).ravel() for k in first}
    found = locate(noisy_record(events), Medium.default(), region=FLOE).located
    matches = match_breaks(found, events)
    assert np.count_nonzero(matches["break_index"] % 2 == 0) >= 7
    nearest = np.hypot(found["x_m"][:, None] - events["x_m"][None, :],
                       found["y_m"][:, None] - events["y_m"][None, :]).min(axis=1)
    assert np.all(nearest < 0.5)


def test_noise_alone_triggers_nothing():
    """The thresholds come from the record's own noise: 10 s of it, flat or
    shaped, give no pick at all."""
    for spectrum in ("flat", "knudsen"):
        silence = Record(t_s=np.arange(int(10 * FS)) / FS, p_pa=np.zeros((4, int(10 * FS))),
                         fs_hz=FS, hydrophones_xyz_m=ARRAY)
        picks = pick_record(add_noise(silence, AmbientNoise(70.0, spectrum, seed=8)))
        assert len(picks) == 0


def test_aic_picks_a_change_of_variance_to_a_sample():
    rng = np.random.default_rng(6)
    for onset in (120, 157, 301):
        x = rng.normal(0, 1.0, 400)
        x[onset:] += rng.normal(0, 8.0, 400 - onset)
        picked, sigma = aic_pick(x, noise=1.0)
        assert abs(picked - onset) <= 2 and 0.5 <= sigma <= 3


@pytest.mark.parametrize("hydrophones, message", [
    (ARRAY[0], "one channel; locating needs at least 3"),
    (ARRAY[:2], "2 hydrophone\\(s\\); locating needs at least 3"),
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
    blank.hydrophones_xyz_m = ARRAY * [1, 1, 8]  # 40 m deep: below the seafloor
    with pytest.raises(ValueError, match="hydrophone 0: receiver depth 40.0 m is not in the "
                                         "water"):
        locate(blank, Medium.default())


def test_locate_command_writes_the_table_the_figure_and_the_comparison(tmp_path):
    events = separated_jumps(4, 0.3, seed=7)
    write_record(noisy_record(events), tmp_path)
    header = ",".join(["t_s", "iter", "id1", "id2", "x_m", "y_m", "length_m", "nx", "ny",
                       "opening_m", "energy_j"])
    rows = np.column_stack([events[k] for k in header.split(",")])
    np.savetxt(tmp_path / "breaks.csv", rows, delimiter=",", header=header, comments="")
    (tmp_path / "run.json").write_text(json.dumps({"floe_size_m": 30.0, "notch_m": 10.0,
                                                   "ice_thickness_m": 1.75}))
    out = tmp_path / "where"
    assert cli.main(["locate", str(tmp_path), "--out", str(out)]) == 0
    lines = (out / "located.csv").read_text().splitlines()
    assert lines[0] == "t0_s,x_m,y_m,sx_m,sy_m,channels,residual_s,snr_db"
    assert len(lines) == 5
    meta = json.loads((out / "locate.json").read_text())
    assert meta["comparison_with_breaks"]["matched"] == 4
    assert meta["comparison_with_breaks"]["error_m_quartiles"][1] < 0.4
    assert (out / "figures" / "located.png").stat().st_size > 20000
    assert (out / "unlocated.csv").read_text().startswith("t_first_s,channels,reason")


def test_locate_command_names_what_is_missing(tmp_path):
    one = synthesize(separated_jumps(1, 0.3, seed=1), Medium.default(), ARRAY[0],
                     fs_hz=4000.0, window_s=0.05, progress=False)
    write_record(one, tmp_path)
    with pytest.raises(SystemExit, match="one channel; locating needs at least 3"):
        cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit, match="no such record"):
        cli.main(["locate", str(tmp_path / "nothing"), "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit, match="no such file"):
        cli.main(["locate", str(tmp_path), "--out", str(tmp_path / "o"), "--medium-from",
                  str(tmp_path / "run.json")])
