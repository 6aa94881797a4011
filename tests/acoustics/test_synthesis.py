"""Crack jumps → hydrophone record: conventions, causality, linearity, energy."""
import numpy as np
import pytest

from icefrac_acoustics import (COLUMNS, HalfSpace, Layer, Medium, jump_spectrum,
                               rms_history, spectrum, synthesize)
from icefrac_acoustics.synthesis import antialias_response

HYDROPHONE = (31.75, 15.0, 5.0)
FS = 20000.0


def jumps(t, x, y=15.0, length=1.2, opening=1e-4):
    t = np.atleast_1d(np.asarray(t, dtype=float))
    n = t.size
    full = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()  # noqa: E731
    return {"t_s": t, "iter": np.arange(n, dtype=float), "id1": np.arange(n, dtype=float),
            "id2": np.arange(n, dtype=float) + 1, "x_m": full(x), "y_m": full(y),
            "length_m": full(length), "nx": np.zeros(n), "ny": np.ones(n),
            "opening_m": full(opening), "energy_j": np.ones(n)}


def test_record_spectrum_is_source_times_field_in_free_space():
    """End to end through the FFTs and shifts: in a uniform stack the record's
    spectrum is S(ω) times the monopole-plus-image field at the jump's time."""
    medium = Medium(Layer(1.75, 1025.0, 1440.0), Layer(28.25, 1025.0, 1440.0),
                    HalfSpace(1025.0, 1440.0))
    t0, x = 0.0123, 25.0
    rec = synthesize(jumps(t0, x), medium, HYDROPHONE, fs_hz=FS, window_s=0.1,
                     duration_s=0.2)
    f, spec = spectrum(rec.p_pa, FS)
    keep = (f > 20) & (f < 6000)
    f, spec = f[keep], spec[keep]
    omega = 2 * np.pi * f
    r, h, z = 31.75 - x, 0.875, 5.0
    direct, image = np.hypot(r, z - h), np.hypot(r, z + h)
    k = omega / 1440.0
    field = np.exp(1j * k * direct) / direct - np.exp(1j * k * image) / image
    cos_angle = r / direct  # the jump runs along +x, toward the hydrophone
    expected = jump_spectrum(omega, 1.2, 1e-4, cos_angle, medium) * field \
        * np.exp(1j * omega * t0) * antialias_response(omega, FS)
    assert np.max(np.abs(spec - expected)) / np.max(np.abs(expected)) < 1e-3


def test_nothing_arrives_before_the_fastest_possible_travel_time():
    medium = Medium.default()
    t0, x = 0.05, 18.0
    rec = synthesize(jumps(t0, x), medium, HYDROPHONE, fs_hz=FS, duration_s=0.4)
    slant = np.hypot(31.75 - x, 5.0 - 0.875)
    first = t0 + slant / medium.max_speed_m_s
    early = rec.p_pa[rec.t_s < first]
    assert np.abs(rec.p_pa).max() > 0
    assert np.abs(early).max() < 1e-3 * np.abs(rec.p_pa).max()


def test_antialias_filter_is_causal_and_unity_at_low_frequency():
    fine = 40 * FS  # sampled far past its corner, so the spectrum ends near zero
    omega = 2 * np.pi * np.fft.rfftfreq(1 << 16, 1 / fine)
    response = antialias_response(omega, FS)
    assert abs(response[0] - 1) < 1e-12
    corner = antialias_response(np.array([2 * np.pi * 0.4 * FS]), FS)[0]
    assert abs(corner) == pytest.approx(2 ** -0.5, rel=1e-9)  # −3 dB at the corner
    # exp(−iωt) convention: the time response is the inverse FFT of the
    # conjugate; the end of the array is the time just before t = 0.
    impulse = np.fft.irfft(np.conj(response), 1 << 16)
    assert np.abs(impulse[-2000:]).max() < 1e-6 * np.abs(impulse).max()


def test_two_jumps_are_the_sum_of_each_alone():
    medium = Medium.default()
    kwargs = dict(fs_hz=FS, duration_s=0.5)
    both = synthesize({k: np.concatenate([a, b]) for (k, a), b in
                       zip(jumps(0.01, 20.0).items(), jumps(0.13, 26.0, y=14.2).values())},
                      medium, HYDROPHONE, **kwargs)
    one = synthesize(jumps(0.01, 20.0), medium, HYDROPHONE, **kwargs)
    two = synthesize(jumps(0.13, 26.0, y=14.2), medium, HYDROPHONE, **kwargs)
    # Each run's contour is set by its own farthest jump, so the sum agrees to
    # the quadrature's accuracy, not to round-off.
    assert np.max(np.abs(both.p_pa - one.p_pa - two.p_pa)) < 1e-8 * np.abs(both.p_pa).max()


def test_pressure_scales_linearly_with_the_opening():
    medium = Medium.default()
    small = synthesize(jumps(0.02, 22.0, opening=1e-4), medium, HYDROPHONE, fs_hz=FS)
    large = synthesize(jumps(0.02, 22.0, opening=3e-4), medium, HYDROPHONE, fs_hz=FS)
    f, s_small = spectrum(small.p_pa, FS)
    _, s_large = spectrum(large.p_pa, FS)
    assert np.allclose(s_large, 3 * s_small, rtol=1e-9, atol=1e-12 * np.abs(s_large).max())


def test_default_window_holds_the_reverberation():
    medium = Medium.default()
    ev = jumps(0.01, 10.0)  # the farthest jump on the 30 m floe's crack line
    short = synthesize(ev, medium, HYDROPHONE, fs_hz=FS, duration_s=1.0)
    long = synthesize(ev, medium, HYDROPHONE, fs_hz=FS, duration_s=1.0, window_s=0.8)
    assert np.sum((short.p_pa - long.p_pa) ** 2) < 1e-4 * np.sum(long.p_pa ** 2)


def test_parseval_between_record_and_spectrum():
    rec = synthesize(jumps([0.01, 0.07], [12.0, 27.0]), Medium.default(), HYDROPHONE,
                     fs_hz=FS, duration_s=0.3)
    f, spec = spectrum(rec.p_pa, FS)
    n, df = rec.p_pa.size, f[1] - f[0]
    weights = np.full(f.size, 2.0)
    weights[0] = 1.0
    if n % 2 == 0:
        weights[-1] = 1.0
    assert np.sum(rec.p_pa ** 2) / FS == pytest.approx(df * np.sum(weights * np.abs(spec) ** 2),
                                                        rel=1e-10)


def test_rms_history_of_a_sine_is_amplitude_over_root_two():
    fs, amplitude = 8000.0, 3.5
    t = np.arange(int(2.0 * fs)) / fs
    times, rms = rms_history(amplitude * np.sin(2 * np.pi * 250.0 * t), fs, window_s=0.012)
    assert times.size == int(2.0 / 0.012)
    assert np.allclose(rms, amplitude / np.sqrt(2), rtol=1e-3)


def test_no_jumps_gives_silence_of_the_asked_length():
    rec = synthesize({c: np.empty(0) for c in COLUMNS}, Medium.default(), HYDROPHONE,
                     fs_hz=FS, duration_s=0.25)
    assert rec.p_pa.size == 5000 and not rec.p_pa.any()


def test_windows_past_the_end_are_cut_and_counted():
    with pytest.warns(UserWarning, match="cut"):
        rec = synthesize(jumps(0.09, 20.0), Medium.default(), HYDROPHONE, fs_hz=FS,
                         duration_s=0.1)
    assert rec.meta["cut_windows"] == 1 and rec.p_pa.size == 2000


def test_record_without_duration_is_extended_to_hold_every_window():
    rec = synthesize(jumps([0.0, 1.3], 20.0), Medium.default(), HYDROPHONE, fs_hz=FS)
    assert rec.meta["duration_extended"] and rec.t_s[-1] > 1.3 + 0.19


def _broken(column, value, row=1):
    ev = jumps([0.01, 0.02, 0.03], 20.0)
    ev[column] = ev[column].copy()
    ev[column][row] = value
    return ev


@pytest.mark.parametrize("events, message", [
    ({k: v for k, v in jumps(0.01, 20.0).items() if k != "opening_m"}, "missing column.*opening_m"),
    (_broken("x_m", np.nan), "x_m has a non-finite value in row 2"),
    (_broken("length_m", -1.0), "length_m must be positive.*row 2"),
    (_broken("opening_m", -1e-4), "opening_m must be non-negative"),
    (_broken("t_s", 0.001), "sorted in time order"),
    # fluid ice too: a jump's direction across its link is read from (nx, ny)
    (_broken("nx", 0.6), r"crack normal \(nx, ny\) of row 2 is not a unit vector"),
    (_broken("ny", 0.0), r"crack normal \(nx, ny\) of row 2 is not a unit vector"),
])
def test_bad_events_are_refused_naming_what_is_wrong(events, message):
    with pytest.raises(ValueError, match=message):
        synthesize(events, Medium.default(), HYDROPHONE, fs_hz=FS)


@pytest.mark.parametrize("hydrophone, message", [
    ((31.75, 15.0, 1.0), "receiver depth.*not in the water"),
    ((31.75, 15.0, 35.0), "receiver depth.*not in the water"),
    ((31.75, 15.0), "three numbers"),
    ((np.nan, 15.0, 5.0), "finite")])
def test_hydrophone_outside_the_water_is_refused(hydrophone, message):
    with pytest.raises(ValueError, match=message):
        synthesize(jumps(0.01, 20.0), Medium.default(), hydrophone, fs_hz=FS)


def test_record_too_short_for_the_jumps_is_refused():
    with pytest.raises(ValueError, match="ends before 1 of the 2 crack jumps"):
        synthesize(jumps([0.01, 0.5], 20.0), Medium.default(), HYDROPHONE, fs_hz=FS,
                   duration_s=0.3)


def test_a_hydrophone_touching_the_elastic_ice_is_refused_before_memory_runs_out(monkeypatch):
    """0.1 mm under elastic ice, where the crack ends, the evanescent waves
    it hears need wavenumbers to 36/0.1 mm: the kernel alone would take
    200 GiB. Refused naming the depth, before any of it is allocated (it
    took every byte of memory and was killed without a word); 0.25 m under
    the ice, within the same budget, the record is made."""
    import icefrac_acoustics.wavenumber as wavenumber
    monkeypatch.setattr(wavenumber, "available_memory_bytes", lambda: 8 * 2 ** 30)
    elastic = Medium.default(ice="elastic")
    with pytest.raises(ValueError, match=r"receiver_depth_m = 1.7501 m is 0.0001 m from the "
                                         r"source.*360000 rad/m.*GiB available"):
        synthesize(jumps(0.01, 5.0, 6.0), elastic, (14.0, 6.0, 1.7501), fs_hz=FS,
                   duration_s=0.3)
    record = synthesize(jumps(0.01, 5.0, 6.0), elastic, (14.0, 6.0, 2.0), fs_hz=FS,
                        duration_s=0.3)
    assert np.isfinite(record.p_pa).all() and np.abs(record.p_pa).max() > 0


ARRAY = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 8.0],
                  [15.0, -1.75, 5.0]])


def test_each_channel_of_an_array_is_that_hydrophone_alone():
    """Channels share kernels (one per depth; here two) and source spectra;
    each must still be the record of its hydrophone alone."""
    medium = Medium.default()
    ev = jumps([0.01, 0.06, 0.2], [12.0, 20.0, 27.0], y=[15.0, 14.0, 16.5])
    kwargs = dict(fs_hz=10000.0, duration_s=0.5, window_s=0.1)
    array = synthesize(ev, medium, ARRAY, **kwargs)
    assert array.p_pa.shape == (4, 5000) and array.hydrophones_xyz_m.shape == (4, 3)
    assert array.meta["hydrophones_xyz_m"] == ARRAY.tolist()
    assert len(array.meta["field_evaluation"]) == 2
    for channel, xyz in enumerate(ARRAY):
        alone = synthesize(ev, medium, xyz, **kwargs)
        assert alone.p_pa.ndim == 1
        scale = np.abs(alone.p_pa).max()
        assert scale > 0
        assert np.max(np.abs(array.p_pa[channel] - alone.p_pa)) < 1e-8 * scale


def test_an_array_of_one_row_is_a_two_dimensional_record():
    rec = synthesize(jumps(0.01, 20.0), Medium.default(), [HYDROPHONE], fs_hz=FS,
                     duration_s=0.2)
    assert rec.p_pa.shape == (1, 4000) and rec.channels.shape == (1, 4000)


def test_many_ranges_go_through_the_range_grid_and_agree_with_the_direct_sum():
    """Enough jumps that the field is interpolated from the range grid; the
    record must be the one summed directly, jump by jump."""
    rng = np.random.default_rng(5)
    n = 1500
    ev = jumps(np.sort(rng.uniform(0.0, 0.9, n)), rng.uniform(5.0, 28.0, n),
               y=rng.uniform(5.0, 25.0, n), opening=1e-5)
    grid = synthesize(ev, Medium.default(), HYDROPHONE, fs_hz=4000.0, window_s=0.1,
                      duration_s=1.1)
    assert "range grid" in grid.meta["field_evaluation"]["5 m"]
    parts = [synthesize({k: v[part::10] for k, v in ev.items()}, Medium.default(),
                        HYDROPHONE, fs_hz=4000.0, window_s=0.1, duration_s=1.1)
             for part in range(10)]
    assert all(p.meta["field_evaluation"]["5 m"] == "direct" for p in parts)
    direct = sum(p.p_pa for p in parts)
    assert np.max(np.abs(grid.p_pa - direct)) < 1e-8 * np.abs(direct).max()


@pytest.mark.parametrize("array, message", [
    (np.zeros((3, 2)), r"\(N, 3\) array"),
    (np.zeros((0, 3)), r"\(N, 3\) array"),
    ([[31.75, 15.0, 5.0], [1.0, np.inf, 5.0]], "finite.*row 1"),
    ([[31.75, 15.0, 5.0], [-1.75, 15.0, 0.5]], "hydrophone 1: receiver depth.*not in the water"),
])
def test_bad_arrays_are_refused_naming_the_hydrophone(array, message):
    with pytest.raises(ValueError, match=message):
        synthesize(jumps(0.01, 20.0), Medium.default(), array, fs_hz=FS)


def test_compiled_pair_records_are_the_windows_of_field_times_directivity_times_emission():
    """windows.pair_records against the numpy expression it replaces: per
    pair the field interpolated in two tables (two frequency groups, two
    orders), the moving crack's (e^{iωs} − e^{iω(s+τ)})/τ (and −iω e^{iωs} at
    τ = 0), the jump's emission, conjugated, inverse-transformed and added,
    times e^{σt}, into its channel from its first sample on; pairs far
    apart, folded at r = 0, more near one another than one group takes, and
    windows cut at both ends of the record."""
    from icefrac_acoustics.source import moving_crack_factor
    from icefrac_acoustics.fftw import WindowTransform
    from icefrac_acoustics.windows import end_to_end, pair_records
    rng = np.random.default_rng(2)
    n_window, spacing, damping = 64, 2 * np.pi * 5.0, 17.0
    n_freq = n_window // 2 + 1
    omega = spacing * np.arange(n_freq) + 1j * damping
    groups = [np.arange(0, 12), np.arange(12, n_freq)]  # the frequencies of each table
    columns = [40, 25]
    tables = [rng.normal(size=(2 * c, g.size)) + 1j * rng.normal(size=(2 * c, g.size))
              for c, g in zip(columns, groups)]
    # the first folds onto rows 2, 1, 0, 1, …; then 37 within a few rows
    first = np.concatenate([[-2, 5, 20], rng.integers(-3, 12, 37)])
    pairs = first.size
    firsts = [first, first // 2]
    stencils = rng.normal(size=(2, pairs, 6))
    order_weights = rng.normal(size=(pairs, 2))
    start, tau = rng.uniform(-0.005, 0.02, pairs), rng.uniform(0.0, 2e-3, pairs)
    tau[1::4] = 0.0
    emitted = rng.normal(size=(2, n_freq)) + 1j * rng.normal(size=(2, n_freq))
    jump, channel = rng.integers(0, 2, pairs), rng.integers(0, 2, pairs)
    first_sample = rng.integers(-40, 300, pairs)
    undamp = np.exp(damping * np.arange(n_window) / 1000.0)
    pressure = np.zeros((2, 320))
    transform = WindowTransform(n_window)
    pair_records(end_to_end(tables), np.array(columns), end_to_end(groups), np.array(firsts),
                 stencils, order_weights, start, tau, jump, emitted, omega[0], spacing,
                 np.argsort(first, kind="stable"), channel, first_sample, undamp,
                 transform.plan, transform.spectrum, transform.window, pressure)
    expected = np.zeros((2, 320 + 2 * n_window))
    for p in range(pairs):
        field = np.empty(n_freq, dtype=complex)
        for t, c, g, f, l in zip(tables, columns, groups, firsts, stencils):
            rows_used = np.abs(f[p] + np.arange(l.shape[1]))
            field[g] = sum(order_weights[p, o] * (l[p] @ t[o * c + rows_used]) for o in range(2))
        spectrum = np.conj(field * moving_crack_factor(omega, tau[p], start[p]) * emitted[jump[p]])
        at = first_sample[p] + n_window
        window = np.fft.irfft(spectrum, n_window) * n_window
        expected[channel[p], at:at + n_window] += window * undamp
    expected = expected[:, n_window:n_window + 320]
    assert np.abs(expected).max() > 0
    assert np.allclose(pressure, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
