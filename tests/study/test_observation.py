"""Observation folders: read back as written, and every bad one refused by name."""
import json

import numpy as np
import pytest

from icefrac_study.observation import Setup, read_observation, write_observation

FS = 8000.0
SETUP = Setup(size_m=4.0, notch_m=4.0 / 3, thickness_m=1.75,
              hydrophones_xyz_m=((5.75, 2.0, 5.0), (2.0, 5.75, 5.0)), cod_rate_m_s=5e-3,
              duration_s=0.5, fs_hz=FS)


def record(channels=2, seconds=0.5, fs=FS):
    rng = np.random.default_rng(1)
    return rng.normal(0.0, 1.0, (channels, int(round(seconds * fs))))


@pytest.fixture
def good(tmp_path):
    return write_observation(tmp_path / "obs", SETUP, record())


def edit_json(folder, **changes):
    path = folder / "observation.json"
    facts = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            facts.pop(key)
        else:
            facts[key] = value
    path.write_text(json.dumps(facts))


def edit_npz(folder, **changes):
    path = folder / "pressure.npz"
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    np.savez(path, **arrays)


def test_an_observation_reads_back_as_written(good):
    p = record()
    observation = read_observation(good)
    assert observation.setup == SETUP
    assert observation.name == "obs" and observation.source == "observation.json"
    np.testing.assert_array_equal(observation.p_pa, p)
    assert observation.record.channels.shape == (2, 4000)
    # unit white noise at 8 kHz: 2/fs Pa²/Hz, 84 dB re 1 µPa²/Hz, measured from the record
    assert observation.noise_db == pytest.approx(10 * np.log10(2 / FS / 1e-12), abs=1.0)
    assert observation.noise_source == "measured from the record"


def test_a_noise_level_given_is_taken_and_one_that_is_not_finite_refused(good):
    edit_json(good, noise_level_db=65.5)
    observation = read_observation(good)
    assert (observation.noise_db, observation.noise_source) == (65.5, "observation.json")
    edit_json(good, noise_level_db=None)
    facts = json.loads((good / "observation.json").read_text())
    (good / "observation.json").write_text(json.dumps({**facts, "noise_level_db": None}))
    assert read_observation(good).noise_db is None
    for bad in (float("nan"), float("inf"), "loud"):
        (good / "observation.json").write_text(json.dumps({**facts, "noise_level_db": bad}))
        with pytest.raises(ValueError, match="noise_level_db must be a finite number"):
            read_observation(good)


def test_a_longer_record_is_cut_to_the_stated_duration_from_t_zero(tmp_path):
    folder = write_observation(tmp_path / "obs", SETUP, record(seconds=0.8))
    edit_npz(folder, t_s=np.arange(6400) / FS - 0.1)   # starts 0.1 s before the loading
    observation = read_observation(folder)
    np.testing.assert_array_equal(observation.p_pa, record(seconds=0.8)[:, 800:4800])


@pytest.mark.parametrize("key", ["size_m", "notch_m", "thickness_m", "hydrophone_xyz_m",
                                 "cod_rate_m_s", "duration_s"])
def test_a_missing_key_is_named(good, key):
    edit_json(good, **{key: None})
    with pytest.raises(ValueError, match=f"missing key\\(s\\) {key}"):
        read_observation(good)


def test_a_bad_value_is_named(good):
    edit_json(good, cod_rate_m_s=-1.0)
    with pytest.raises(ValueError, match="cod_rate_m_s must be a positive number"):
        read_observation(good)
    edit_json(good, cod_rate_m_s=5e-3, notch_m=5.0)
    with pytest.raises(ValueError, match="notch_m = 5.0 m must be shorter than size_m"):
        read_observation(good)


@pytest.mark.parametrize("depth, where", [(1.0, "ice"), (40.0, "below the seabed"),
                                          (-1.0, "air")])
def test_a_hydrophone_outside_the_water_is_named(good, depth, where):
    edit_json(good, hydrophone_xyz_m=[[5.75, 2.0, 5.0], [2.0, 5.75, depth]])
    with pytest.raises(ValueError, match=r"hydrophone_xyz_m: hydrophone 1: receiver depth "
                                         f"{depth} m is not in the water"):
        read_observation(good)


def test_a_record_shorter_than_the_duration_is_refused(tmp_path):
    folder = write_observation(tmp_path / "obs", SETUP, record(seconds=0.4))
    with pytest.raises(ValueError, match=r"lasts 0.4 s from t = 0, shorter than duration_s "
                                         r"= 0.5 s"):
        read_observation(folder)


def test_a_record_that_starts_after_the_loading_is_refused(good):
    edit_npz(good, t_s=np.arange(4000) / FS + 0.01)
    with pytest.raises(ValueError, match="starts at t = 0.01 s, after the loading started"):
        read_observation(good)


def test_a_sampling_rate_that_does_not_match_t_s_is_refused(good):
    edit_npz(good, fs_hz=np.float64(16000.0))
    with pytest.raises(ValueError, match="fs_hz = 16000 Hz does not match t_s, which is "
                                         "sampled at 8000 Hz"):
        read_observation(good)
    edit_npz(good, fs_hz=np.float64(FS), t_s=np.r_[np.arange(2000), np.arange(2001, 4001)] / FS)
    with pytest.raises(ValueError, match="t_s is not uniformly sampled"):
        read_observation(good)


def test_missing_record_keys_are_named(good):
    edit_npz(good, fs_hz=None)
    with pytest.raises(ValueError, match="not a pressure record, no fs_hz"):
        read_observation(good)


def test_channels_that_do_not_match_the_hydrophones_are_refused(good):
    edit_json(good, hydrophone_xyz_m=[[5.75, 2.0, 5.0]])
    with pytest.raises(ValueError, match=r"p_pa has 2 channel\(s\) but observation.json "
                                         r"gives 1 hydrophone\(s\)"):
        read_observation(good)
    edit_json(good, hydrophone_xyz_m=[[5.75, 2.0, 5.0], [2.0, 5.75, 6.0]])
    with pytest.raises(ValueError, match="differ from observation.json's hydrophone_xyz_m"):
        read_observation(good)
    edit_json(good, hydrophone_xyz_m=[[5.75, 2.0, 5.0], [2.0, 5.75, 5.0]])
    edit_npz(good, hydrophones_xyz_m=None)
    with pytest.raises(ValueError, match="no hydrophones_xyz_m says where they were"):
        read_observation(good)


def test_a_folder_without_an_observation_is_refused(tmp_path):
    with pytest.raises(ValueError, match="neither observation.json nor a floe run's run.json"):
        read_observation(tmp_path)


def floe_run_folder(folder, record_seconds):
    """A finished floe run's folder as the floe writes it, one hydrophone."""
    folder.mkdir()
    run = {"status": "complete", "floe_size_m": 4.0, "notch_m": 4.0 / 3,
           "ice_thickness_m": 1.75, "ice_density_kg_m3": 900.0,
           "hydrophone_xyz_m": [5.75, 2.0, 5.0],
           "parameters": {"cod_rate": 5e-3, "duration": 0.5, "strength": 4e5, "lmin": 0.3}}
    (folder / "run.json").write_text(json.dumps(run))
    n = int(round(record_seconds * FS))
    np.savez(folder / "pressure.npz", t_s=np.arange(n) / FS, p_pa=np.ones(n),
             fs_hz=np.float64(FS))
    return folder


def test_a_floe_runs_folder_is_an_observation_as_it_stands(tmp_path):
    """The floe's record covers its whole test and beyond: it is cut, never padded."""
    observation = read_observation(floe_run_folder(tmp_path / "run", 0.6))
    assert observation.source == "floe run"
    assert observation.parameters["strength"] == 4e5
    assert observation.setup.hydrophones_xyz_m == ((5.75, 2.0, 5.0),)
    assert observation.setup.duration_s == 0.5 and observation.setup.ice_density_kg_m3 == 900
    p = observation.p_pa
    assert p.shape == (1, 4000) and p.min() == 1.0


def test_a_floe_runs_record_cut_short_is_refused(tmp_path):
    folder = floe_run_folder(tmp_path / "run", 0.3)
    with pytest.raises(ValueError, match="shorter than duration_s = 0.5 s in run.json"):
        read_observation(folder)


def test_an_unfinished_floe_run_is_refused(tmp_path):
    folder = floe_run_folder(tmp_path / "run", 0.5)
    (folder / "run.json").write_text(json.dumps({"status": "running"}))
    with pytest.raises(ValueError, match="status 'running', not 'complete'"):
        read_observation(folder)


def test_the_ice_the_simulations_hear_through_is_read_written_and_keyed(tmp_path):
    from dataclasses import replace
    from icefrac_study.simulate import Hearing
    fluid = replace(SETUP, ice="fluid")
    folder = write_observation(tmp_path / "obs", fluid, record())
    assert read_observation(folder).setup.ice == "fluid"
    assert fluid.medium().ice.__class__ is not replace(SETUP, ice="elastic").medium().ice.__class__
    # records heard through another ice are another hearing: their features are not shared
    assert Hearing(fluid).key() != Hearing(replace(SETUP, ice="elastic")).key()
    edit_json(folder, ice="slush")
    with pytest.raises(ValueError, match="observation.json: ice must be one of fluid, elastic"):
        read_observation(folder)
    with pytest.raises(ValueError, match="ice must be one of"):
        replace(SETUP, ice="solid")
