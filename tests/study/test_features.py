"""Features of a record respond to the source as the source model says they must."""
import numpy as np
import pytest

from icefrac_acoustics import CrackSource
from icefrac_study.features import NAMES, channel_features, combine, transform, untransform
from icefrac_study.observation import Setup
from icefrac_study.recording import recorder
from icefrac_study.simulate import Hearing

FS = 10000.0
SETUP = Setup(size_m=12.0, notch_m=4.0, thickness_m=1.75,
              hydrophones_xyz_m=((13.75, 6.0, 5.0), (6.0, 13.75, 5.0)), cod_rate_m_s=1e-2,
              duration_s=1.0, fs_hz=FS)
TIMES = 0.1 + 0.06 * np.arange(10)   # jumps far enough apart to be heard one by one


def jumps(times=TIMES, length_m=0.4, opening_m=1e-4):
    """Crack jumps running along the ligament of the 12 m floe."""
    rng = np.random.default_rng(1)
    n = len(times)
    angle = rng.uniform(0.0, np.pi, n)
    return {"t_s": np.asarray(times, float), "iter": np.arange(n, dtype=float),
            "id1": np.zeros(n), "id2": np.ones(n), "x_m": np.linspace(4.5, 11.5, n),
            "y_m": 6.0 + rng.uniform(-0.3, 0.3, n), "length_m": np.full(n, length_m),
            "nx": np.cos(angle), "ny": np.sin(angle), "opening_m": np.full(n, opening_m),
            "energy_j": np.ones(n)}


def features(events, crack_speed_m_s=500.0):
    record = recorder(Hearing(SETUP).listening()).record(events, CrackSource(crack_speed_m_s))
    return channel_features(record, SETUP)


@pytest.fixture(scope="module")
def base():
    return features(jumps())


def test_every_jump_is_heard_once_and_the_first_on_time(base):
    np.testing.assert_array_equal(base["jumps"], [10, 10])
    # the first sound reaches the hydrophones a few milliseconds after the jump
    assert np.all((base["onset_s"] > TIMES[0]) & (base["onset_s"] < TIMES[0] + 0.01))
    assert np.all(np.diff([base["t10_s"], base["t50_s"], base["t90_s"]], axis=0) > 0)


def test_a_wider_opening_scales_the_pressures_and_nothing_else(base):
    wider = features(jumps(opening_m=2e-4))
    for name in NAMES:
        expected = 2.0 * base[name] if name.endswith("_pa") else base[name]
        np.testing.assert_allclose(wider[name], expected, rtol=1e-9, err_msg=name)


def test_a_later_crack_moves_the_times_and_not_the_sound(base):
    later = features(jumps(times=TIMES + 0.1))
    np.testing.assert_allclose(later["onset_s"], base["onset_s"] + 0.1, atol=2.0 / FS)
    np.testing.assert_allclose(later["t50_s"], base["t50_s"] + 0.1, atol=2.0 / FS)
    for name in ("amplitude_median_pa", "centroid_hz", "jumps"):
        np.testing.assert_allclose(later[name], base[name], rtol=0.02, err_msg=name)


def test_longer_jumps_sound_lower_and_a_faster_crack_higher(base):
    # the spectrum's corner goes with the crack speed over the jump's length
    longer = features(jumps(length_m=0.8))
    faster = features(jumps(), crack_speed_m_s=1000.0)
    assert np.all(longer["centroid_hz"] < base["centroid_hz"])
    assert np.all(faster["centroid_hz"] > base["centroid_hz"])


def test_a_silent_record_gives_finite_features_at_their_floors():
    silent = features({name: column[:0] for name, column in jumps().items()})
    np.testing.assert_array_equal(silent["jumps"], [0, 0])
    np.testing.assert_array_equal(silent["onset_s"], [1.0, 1.0])
    assert all(np.isfinite(v) for v in combine(silent).values())


def test_channels_combine_as_the_mean_of_the_logarithms(base):
    combined = combine(base)
    one = combine(base, [1])
    for name in NAMES:
        assert combined[name] == pytest.approx(np.mean(transform(name, base[name])))
        assert untransform(name, one[name]) == pytest.approx(base[name][1])
