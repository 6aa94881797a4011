"""What a record says about the ice: features computed alike for observed and simulated records.

Each channel of a record gives one value of every feature in :data:`FEATURES`
(:func:`channel_features`); an observation's feature is the mean over its
channels of the feature's transform (:func:`combine`), the logarithm, since
every feature is a positive scale (a time, a count, a pressure, a frequency)
and seed-to-seed scatter is relative.

Why these (docs/identification.md; source model of
:mod:`icefrac_acoustics.source`): with the crack-band softening the links'
breaking elongation εb·l = 1.35 ft/E · l/L̄ is the same for every spacing, so a
jump opens by D₀ ∝ ft whatever its length L ≈ L̄. Its pressure at low
frequencies is p ∝ ρ₁H₁ L D₀ / T² with the rise time T = L/v_c, so
p ∝ D₀ v_c²/L: the amplitudes go with ft/L̄; the spectrum's corner goes with
v_c/L, so the centroid with 1/L̄ and not with ft. Under a COD ramp every
strain in the floe is proportional to the COD, so a floe of strength λ·ft
breaks its links at λ times the COD, i.e. λ times later: the times of the
first jump and of the energy's arrival go with ft/(COD rate), and the
spacing moves them only through the size effect, which is what floes of
different sizes tell apart. The number of jumps goes with the crack's
length over L̄.
"""
from dataclasses import dataclass

import numpy as np

from icefrac_acoustics import Picker, rms_history
from icefrac_acoustics.detect import pick_record

#: Distance the amplitudes are normalised to, m.
REFERENCE_DISTANCE_M = 10.0
#: A jump's peak pressure is taken over this long after its onset, s
#: (the ice and water arrivals; the seafloor's come 35 ms and more later).
PEAK_WINDOW_S = 0.005
#: RMS averaging time (the paper's Fig. 13), s.
RMS_WINDOW_S = 0.012
#: Floors of the features that a silent record would make zero (1 µPa, the
#: reference pressure of underwater acoustics; 1 Hz).
PRESSURE_FLOOR_PA = 1e-6
FREQUENCY_FLOOR_HZ = 1.0


@dataclass(frozen=True)
class Feature:
    """A feature: its ``name`` (with its unit), ``unit`` and what it measures."""

    name: str
    unit: str
    what: str


FEATURES = (
    Feature("onset_s", "s", "time of the first onset picked (the first crack jump heard)"),
    Feature("t10_s", "s", "time by which 10 % of the record's acoustic energy has arrived"),
    Feature("t50_s", "s", "time by which 50 % of the energy has arrived"),
    Feature("t90_s", "s", "time by which 90 % of the energy has arrived"),
    Feature("jumps", "1", "onsets picked (crack jumps, or bursts of them, heard apart)"),
    Feature("amplitude_median_pa", "Pa", "median peak pressure of the picked jumps, "
            "normalised to 10 m (none picked: the record's largest)"),
    Feature("amplitude_p90_pa", "Pa", "90th percentile of those peak pressures, at 10 m"),
    Feature("centroid_hz", "Hz", "spectral centroid of the record (power-weighted mean "
            "frequency)"),
    Feature("rms_max_pa", "Pa", "largest 12 ms RMS pressure (the paper's Fig. 13), at 10 m"),
    Feature("rms_active_s", "s", "time the 12 ms RMS pressure spends above a tenth of its "
            "largest value"),
)
NAMES = tuple(f.name for f in FEATURES)


def ligament_distance_m(setup):
    """Distance from each hydrophone of ``setup`` to the middle of the floe's
    ligament (where the crack runs, halfway from the notch tip to the far edge)
    at mid-thickness of the ice, m: a record of one hydrophone does not say
    where each jump was, so amplitudes are normalised with this one distance."""
    middle = np.array([0.5 * (setup.notch_m + setup.size_m), 0.5 * setup.size_m,
                       0.5 * setup.thickness_m])
    return np.linalg.norm(np.array(setup.hydrophones_xyz_m) - middle, axis=1)


#: Onsets set against the 50 ms before them, as a long-term average: a jump is
#: picked where it rises out of quiet, its seafloor paths are not.
PICKER = Picker(before_s=0.05)


def channel_features(record, setup, picker=PICKER):
    """Every feature of every channel of ``record`` (a (channels, samples)
    :class:`icefrac_acoustics.Record` from t = 0) taken at ``setup``'s
    hydrophones: a dict of arrays, one value per channel, in :data:`NAMES`."""
    p = np.atleast_2d(record.p_pa)
    fs = record.fs_hz
    n_channels, n = p.shape
    duration = n / fs
    scale = ligament_distance_m(setup) / REFERENCE_DISTANCE_M
    picks = pick_record(record, picker)
    values = {name: np.empty(n_channels) for name in NAMES}
    energy = np.cumsum(p * p, axis=1)
    spectrum = np.abs(np.fft.rfft(p, axis=1)) ** 2
    freq = np.fft.rfftfreq(n, 1.0 / fs)
    width = int(round(PEAK_WINDOW_S * fs))
    for c in range(n_channels):
        onsets = picks.time_s[picks.channel == c]
        first = np.clip(np.round(onsets * fs).astype(int), 0, n - 1)
        peaks = np.array([np.abs(p[c, i:i + width]).max() for i in first]) * scale[c]
        if not peaks.size:
            # nothing picked (a crack lost in the noise): the loudest moment heard, so
            # that the amplitudes fall continuously with the jumps' into the noise
            peaks = np.abs(p[c]).max(initial=0.0, keepdims=True) * scale[c]
        total = energy[c, -1]
        if total > 0:
            t10, t50, t90 = np.searchsorted(energy[c], total * np.array([0.1, 0.5, 0.9])) / fs
            centroid = float(np.sum(freq * spectrum[c]) / np.sum(spectrum[c]))
        else:
            t10 = t50 = t90 = duration
            centroid = 0.0
        _, rms = rms_history(p[c], fs, RMS_WINDOW_S)
        rms_max = rms.max(initial=0.0)
        active = np.count_nonzero(rms > 0.1 * rms_max) * RMS_WINDOW_S if rms_max > 0 else 0.0
        values["onset_s"][c] = onsets.min() if onsets.size else duration
        values["t10_s"][c], values["t50_s"][c], values["t90_s"][c] = t10, t50, t90
        values["jumps"][c] = onsets.size
        values["amplitude_median_pa"][c] = np.median(peaks)
        values["amplitude_p90_pa"][c] = np.percentile(peaks, 90)
        values["centroid_hz"][c] = centroid
        values["rms_max_pa"][c] = rms_max * scale[c]
        values["rms_active_s"][c] = active
    return values


def transform(name, value):
    """The scale a feature is compared on: log(1 + n) for the count, the
    logarithm otherwise (floored, so that a silent record stays finite)."""
    value = np.asarray(value, dtype=float)
    if name == "jumps":
        return np.log1p(value)
    if name.endswith("_hz"):
        return np.log(np.maximum(value, FREQUENCY_FLOOR_HZ))
    if name.endswith("_pa"):
        return np.log(np.maximum(value, PRESSURE_FLOOR_PA))
    return np.log(np.maximum(value, 1e-6))


def untransform(name, value):
    """The inverse of :func:`transform` (a feature back in its unit)."""
    value = np.asarray(value, dtype=float)
    return np.expm1(value) if name == "jumps" else np.exp(value)


def combine(per_channel, channels=None):
    """An observation's features from its channels' (:func:`channel_features`):
    the mean over ``channels`` (indices; None: all) of each transform. Returns
    a dict of transformed values."""
    out = {}
    for name in NAMES:
        values = np.asarray(per_channel[name], dtype=float)
        chosen = values if channels is None else values[list(channels)]
        out[name] = float(np.mean(transform(name, chosen)))
    return out
