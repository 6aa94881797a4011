"""Ambient noise: its level and shape as asked, seeded, independent per channel."""
import numpy as np
import pytest

from icefrac_acoustics.analysis import spectrogram_db
from icefrac_acoustics.noise import AmbientNoise, add_noise, ambient_noise
from icefrac_acoustics.synthesis import Record, antialias_response

FS = 20000.0


def mean_level(p, lo_hz, hi_hz, segment_s=0.0128):
    f, _, level = spectrogram_db(p, FS, segment_s)
    band = (f >= lo_hz) & (f <= hi_hz)
    # The mean of the power, not of the dB (the dB of a χ² variable is biased).
    return 10 * np.log10(np.mean(10 ** (level[band] / 10)))


def test_flat_noise_has_the_asked_spectrum_level_below_the_antialias_corner():
    p = ambient_noise(AmbientNoise(60.0, seed=3), 1, int(4 * FS), FS)[0]
    for lo, hi in ((200, 1000), (2000, 6000)):
        assert mean_level(p, lo, hi) == pytest.approx(60.0, abs=0.3)
    # Above the corner, the recorder's anti-alias filter (−15 dB at 9.8 kHz).
    filtered = 20 * np.log10(abs(antialias_response(np.array([2 * np.pi * 9800.0]), FS)[0]))
    assert filtered < -14
    assert mean_level(p, 9700, 9900) == pytest.approx(60.0 + filtered, abs=0.5)
    # Its variance is the density times the band it fills, 8 kHz or so.
    assert np.var(p) == pytest.approx(1e-12 * 1e6 * 0.4 * FS, rel=0.1)


def test_knudsen_noise_falls_five_decibels_per_octave_from_its_level_at_one_kilohertz():
    p = ambient_noise(AmbientNoise(55.0, "knudsen", seed=4), 1, int(4 * FS), FS)[0]
    assert mean_level(p, 900, 1100) == pytest.approx(55.0, abs=0.5)
    assert mean_level(p, 3600, 4400) == pytest.approx(45.0, abs=0.5)
    # Held at its 100 Hz level below 100 Hz (fine bins, so as not to reach DC).
    assert mean_level(p, 40, 90, segment_s=0.2) == pytest.approx(55.0 + 5 * np.log2(10),
                                                                  abs=0.5)


def test_noise_is_seeded_and_independent_between_channels():
    noise = AmbientNoise(50.0, seed=11)
    a = ambient_noise(noise, 3, 20000, FS)
    assert np.array_equal(a, ambient_noise(noise, 3, 20000, FS))
    assert not np.array_equal(a, ambient_noise(AmbientNoise(50.0, seed=12), 3, 20000, FS))
    correlation = np.corrcoef(a)
    assert np.max(np.abs(correlation - np.eye(3))) < 0.05


def test_add_noise_keeps_the_clean_record_and_says_what_it_added():
    clean = Record(t_s=np.arange(1000) / FS, p_pa=np.zeros((2, 1000)), fs_hz=FS,
                   meta={"events": 0}, hydrophones_xyz_m=np.zeros((2, 3)))
    noisy = add_noise(clean, AmbientNoise(70.0, "knudsen", seed=1))
    assert not clean.p_pa.any() and noisy.p_pa.shape == (2, 1000) and noisy.p_pa.any()
    assert noisy.meta["noise"]["spectrum"] == "knudsen" and noisy.meta["events"] == 0
    assert "noise" not in clean.meta


@pytest.mark.parametrize("kwargs, message", [
    (dict(level_db=float("nan")), "level_db"), (dict(level_db=50.0, spectrum="pink"), "spectrum"),
    (dict(level_db=50.0, seed=-1), "seed"), (dict(level_db=True), "level_db"),
    (dict(level_db="60"), "level_db")])
def test_bad_noise_is_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AmbientNoise(**kwargs)


def test_a_level_beyond_what_a_float_holds_is_refused_not_written_as_nan():
    silence = Record(t_s=np.arange(1000) / 8000.0, p_pa=np.zeros(1000), fs_hz=8000.0)
    with pytest.raises(ValueError, match="AmbientNoise.level_db = 1e\\+308 dB"):
        add_noise(silence, AmbientNoise(1e308))
