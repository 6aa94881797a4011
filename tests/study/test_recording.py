"""A Recorder's records equal icefrac_acoustics.synthesize's, and its field is made once."""
import warnings

import numpy as np
import pytest

from icefrac_acoustics import CrackSource, Medium, synthesize
from icefrac_study.recording import Listening, Recorder, farthest_range_m, recorder

FS = 8000.0
HYDROPHONES = ((5.75, 2.0, 5.0), (2.0, -1.75, 12.0), (-1.75, 2.0, 5.0))


def jumps(times, seed=1):
    """Crack jumps along the ligament of a 4 m floe."""
    rng = np.random.default_rng(seed)
    n = len(times)
    angle = rng.uniform(0, np.pi, n)
    return {"t_s": np.asarray(times, float), "iter": np.arange(n, dtype=float),
            "id1": np.zeros(n), "id2": np.ones(n), "x_m": rng.uniform(1.4, 3.9, n),
            "y_m": rng.uniform(1.7, 2.3, n), "length_m": rng.uniform(0.2, 0.5, n),
            "nx": np.cos(angle), "ny": np.sin(angle),
            "opening_m": rng.uniform(0.5e-4, 1.5e-4, n), "energy_j": np.ones(n)}


@pytest.fixture(scope="module")
def listening():
    return Listening(Medium.default(), HYDROPHONES, FS, 0.6,
                     farthest_range_m(4.0, HYDROPHONES))


def test_a_record_equals_synthesize_on_every_channel(listening):
    events = jumps([0.05, 0.051, 0.2, 0.33, 0.5])
    source = CrackSource(crack_speed_m_s=600.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the last window runs past the end, in both
        expected = synthesize(events, listening.medium, np.array(HYDROPHONES), fs_hz=FS,
                              duration_s=0.6, source=source, progress=False)
    made = Recorder(listening).record(events, source)
    assert made.p_pa.shape == expected.p_pa.shape == (3, 4800)
    peak = np.abs(expected.p_pa).max(axis=1, keepdims=True)
    assert np.all(peak > 0)
    assert np.max(np.abs(made.p_pa - expected.p_pa) / peak) < 1e-7
    assert made.meta["cut_windows"] == expected.meta["cut_windows"] > 0


def test_the_field_is_made_once_and_reused_for_other_jumps_and_crack_speeds(listening):
    reused = recorder(listening)
    assert recorder(listening) is reused
    first = reused.record(jumps([0.1, 0.3], seed=2), CrackSource(400.0))
    assert not first.meta["transfer_function_reused"]
    again = reused.record(jumps([0.2], seed=3), CrackSource(900.0))
    fresh = Recorder(listening).record(jumps([0.2], seed=3), CrackSource(900.0))
    assert again.meta["transfer_function_reused"]
    made = first.meta["timings_s"]["transfer_function"]
    assert again.meta["timings_s"]["transfer_function"] < 0.1 * made
    np.testing.assert_array_equal(again.p_pa, fresh.p_pa)


def test_jumps_beyond_the_record_or_the_floe_are_refused(listening):
    with pytest.raises(ValueError, match="ends before 1 of the 2 crack jumps"):
        Recorder(listening).record(jumps([0.1, 0.6]), CrackSource())
    far = jumps([0.1])
    far["x_m"] = np.array([40.0])
    with pytest.raises(ValueError, match="beyond the .* m the field was made for"):
        Recorder(listening).record(far, CrackSource())


def test_the_farthest_range_is_the_farthest_corner():
    assert farthest_range_m(4.0, ((5.75, 2.0, 5.0),)) == pytest.approx(np.hypot(5.75, 2.0))
