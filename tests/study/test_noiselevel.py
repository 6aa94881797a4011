"""The noise level of a record, measured where it is quietest: a crack's sound does not
lift it, a noise-free record has none."""
import numpy as np
import pytest

from icefrac_acoustics import AmbientNoise, CrackSource, add_noise
from icefrac_acoustics.noise import ambient_noise
from icefrac_study.noiselevel import noise_level_db
from icefrac_study.observation import Setup
from icefrac_study.recording import recorder
from icefrac_study.simulate import Hearing

SETUP = Setup(size_m=12.0, notch_m=4.0, thickness_m=1.75, hydrophones_xyz_m=((13.75, 6.0, 5.0),),
              cod_rate_m_s=1e-2, duration_s=1.0, fs_hz=10000.0)


def jumps(n=10):
    """Crack jumps along the 12 m floe's ligament, one every 60 ms from 0.1 s."""
    angle = np.random.default_rng(1).uniform(0.0, np.pi, n)
    return {"t_s": 0.1 + 0.06 * np.arange(n), "iter": np.arange(n, dtype=float),
            "id1": np.zeros(n), "id2": np.ones(n), "x_m": np.linspace(4.5, 11.5, n),
            "y_m": np.full(n, 6.0), "length_m": np.full(n, 0.4), "nx": np.cos(angle),
            "ny": np.sin(angle), "opening_m": np.full(n, 1e-4), "energy_j": np.ones(n)}


@pytest.mark.parametrize("level", [60.0, 90.0])
def test_the_level_of_noise_alone_is_read_back(level):
    for seed in range(3):
        p = ambient_noise(AmbientNoise(level, seed=seed), 2, 20000, 20000.0)
        assert noise_level_db(p, 20000.0) == pytest.approx(level, abs=0.7)


def test_a_crack_heard_in_noise_does_not_lift_the_level():
    # ten jumps in one second, each far louder than the noise
    record = recorder(Hearing(SETUP).listening()).record(jumps(), CrackSource(500.0))
    assert noise_level_db(record.p_pa, record.fs_hz) is None          # noise-free
    for level in (60.0, 80.0):
        noisy = add_noise(record, AmbientNoise(level, seed=3))
        assert np.abs(noisy.p_pa).max() > 30 * np.sqrt(10 ** (level / 10) * 1e-12 * 5000)
        assert noise_level_db(noisy.p_pa, noisy.fs_hz) == pytest.approx(level, abs=1.5)


def test_a_record_too_short_to_measure_is_refused():
    with pytest.raises(ValueError, match="too short to measure its noise"):
        noise_level_db(np.ones((1, 100)), 10000.0)
