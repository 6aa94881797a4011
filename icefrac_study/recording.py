"""The records of many floe runs at one set of hydrophones, the field computed once.

An identification synthesises hundreds of records at the same hydrophones in
the same stack; only the crack jumps and the crack speed change from run to
run. The field of a unit monopole (:class:`icefrac_acoustics.TransferFunction`,
one wavenumber kernel per hydrophone depth, and its range grid) depends on
neither, so a :class:`Recorder` makes it once, for the largest range any jump
of the floe can have, and every record after the first reuses it
(:func:`recorder` keeps one per setup in each worker process).

The record is :func:`icefrac_acoustics.synthesize`'s, step for step (the same
window, complex frequency, anti-alias filter, source spectra and overlap-add;
``tests/study/test_recording.py`` checks the two agree): ``synthesize`` builds
its transfer functions afresh in every call and takes none from outside, which
is the one thing this module adds.
"""
from dataclasses import dataclass
import functools
import math
import time

import numpy as np
import pyfftw

from icefrac_acoustics import Record, TransferFunction, validate_breaks
from icefrac_acoustics.events import jump_directions
from icefrac_acoustics.hydrophones import check_in_water, hydrophone_array
from icefrac_acoustics.source import jump_directivity, jump_rate_spectrum, uniform_phasor
from icefrac_acoustics.synthesis import antialias_response

# As in icefrac_acoustics.synthesize: samples a window starts before the
# earliest arrival, how weak the wrapped-around tail may come back, jumps
# per batch of inverse transforms.
LEAD_SAMPLES = 32
WRAP_SUPPRESSION = 0.03
BATCH = 256


@dataclass(frozen=True)
class Listening:
    """Where and how a record is taken: the ``medium``, the hydrophones
    (tuple of (x, y, z) tuples, m), the sampling rate (Hz), the record's
    length (s, from t = 0), the field ``model``, each jump's ``window_s`` and
    ``max_range_m``, the largest horizontal distance from a jump to a
    hydrophone (m)."""

    medium: object
    hydrophones_xyz_m: tuple
    fs_hz: float
    duration_s: float
    max_range_m: float
    model: str = "exact"
    window_s: float = 0.2


class Recorder:
    """Records at one :class:`Listening`, its transfer functions made once.

    ``transfer_s`` is the time it took to make them; ``records`` counts the
    records made with them.
    """

    def __init__(self, listening):
        clock = time.perf_counter()
        self.listening = listening
        medium, fs = listening.medium, listening.fs_hz
        self.hydrophones, _ = hydrophone_array(listening.hydrophones_xyz_m)
        check_in_water(self.hydrophones, medium)
        self.source_depth_m = medium.ice.thickness_m / 2.0
        self.n_window = 1 << math.ceil(math.log2(listening.window_s * fs))
        self.n_samples = int(round(listening.duration_s * fs))
        dt = 1.0 / fs
        # complex frequency ω + iσ: see icefrac_acoustics.synthesis
        self.damping = math.log(1.0 / WRAP_SUPPRESSION) / (self.n_window * dt)
        freq = np.fft.rfftfreq(self.n_window, dt)
        self.omega = 2.0 * np.pi * freq + 1j * self.damping
        self.undamp = np.exp(self.damping * np.arange(self.n_window) * dt)
        self.phasor = uniform_phasor(freq.size, 2.0 * np.pi * (freq[1] - freq[0]),
                                     self.damping)
        self.filter = antialias_response(self.omega, fs)
        depths, self.depth_index = np.unique(self.hydrophones[:, 2], return_inverse=True)
        # every record of every run asks for ranges: the range grid pays at once
        self.fields = [TransferFunction(medium, freq, self.source_depth_m, depth,
                                        listening.model, max_range_m=listening.max_range_m,
                                        damping_per_s=self.damping).for_ranges(math.inf)
                       for depth in depths]
        self.spectra = pyfftw.empty_aligned((BATCH, freq.size), dtype="complex128")
        self.inverse = pyfftw.builders.irfft(self.spectra, n=self.n_window, axis=1,
                                             threads=1, planner_effort="FFTW_ESTIMATE")
        self.transfer_s = time.perf_counter() - clock
        self.records = 0

    def record(self, events, source):
        """The pressure of the crack jumps ``events`` (a ``breaks.csv`` table)
        radiated as ``source`` (:class:`icefrac_acoustics.CrackSource`):
        a :class:`Record` of (channels, samples). Jumps at or after the
        record's end are refused, as ``synthesize`` refuses them."""
        clock = time.perf_counter()
        table = validate_breaks(events)
        medium, fs = self.listening.medium, self.listening.fs_hz
        dt = 1.0 / fs
        late = np.flatnonzero(table["t_s"] >= self.n_samples * dt)
        if late.size:
            raise ValueError(f"{late.size} crack jumps at or after the record's end "
                             f"({self.listening.duration_s} s)")
        h = self.source_depth_m
        dx = self.hydrophones[:, :1] - table["x_m"]
        dy = self.hydrophones[:, 1:2] - table["y_m"]
        r = np.maximum(np.hypot(dx, dy), 1e-3)
        if r.size and r.max() > self.listening.max_range_m:
            raise ValueError(f"a crack jump {r.max():.3g} m from a hydrophone, beyond the "
                             f"{self.listening.max_range_m:.3g} m the field was made for")
        slant = np.hypot(r, self.hydrophones[:, 2:] - h)
        tx, ty = jump_directions(table)
        cos_angle = (tx * dx + ty * dy) / slant
        nearest = np.maximum(slant - 0.5 * table["length_m"], 0.0)
        start = (np.floor((table["t_s"] + nearest / medium.max_speed_m_s) * fs)
                 .astype(np.int64) - LEAD_SAMPLES)
        n_events, n_channels = table["t_s"].size, self.hydrophones.shape[0]
        pressure = np.zeros((n_channels, self.n_samples))
        cut = int(np.count_nonzero(start + self.n_window > self.n_samples))
        for first in range(0, n_events, BATCH):
            batch = slice(first, min(first + BATCH, n_events))
            count = batch.stop - batch.start
            emitted = (jump_rate_spectrum(self.omega, table["length_m"][batch, None],
                                          table["opening_m"][batch, None], medium, source)
                       * self.filter / dt)
            for channel in range(n_channels):
                field_at = self.fields[self.depth_index[channel]]
                offset = table["t_s"][batch] - start[channel, batch] * dt
                spectrum = jump_directivity(self.omega, table["length_m"][batch, None],
                                            cos_angle[channel, batch, None], medium, source,
                                            delay_s=offset[:, None], phasor=self.phasor)
                spectrum *= field_at(r[channel, batch]).T
                spectrum *= emitted
                self.spectra[count:] = 0.0
                np.conj(spectrum, out=self.spectra[:count])
                windows = self.inverse()
                windows *= self.undamp
                for window, n0 in zip(windows, start[channel, batch]):
                    lo, hi = max(n0, 0), min(n0 + window.size, self.n_samples)
                    if hi > lo:
                        pressure[channel, lo:hi] += window[lo - n0:hi - n0]
        self.records += 1
        meta = {"model": self.listening.model, "fs_hz": fs,
                "duration_s": self.listening.duration_s, "events": n_events,
                "cut_windows": cut, "window_samples": self.n_window,
                "source": {"crack_speed_m_s": source.crack_speed_m_s,
                           "roughening_amplitude": source.roughening_amplitude,
                           "roughening_frequency": source.roughening_frequency},
                "timings_s": {"transfer_function": self.transfer_s if self.records == 1
                              else 0.0, "synthesis": time.perf_counter() - clock},
                "transfer_function_reused": self.records > 1}
        return Record(t_s=np.arange(self.n_samples) * dt, p_pa=pressure, fs_hz=fs, meta=meta,
                      hydrophones_xyz_m=self.hydrophones.copy())


@functools.lru_cache(maxsize=4)
def recorder(listening):
    """The :class:`Recorder` of ``listening``, made on first use in this process
    (a Dask worker keeps its recorders from task to task)."""
    return Recorder(listening)


def farthest_range_m(size_m, hydrophones_xyz_m):
    """The largest horizontal distance from a point of a floe of side
    ``size_m`` (its corners) to any of the hydrophones, m."""
    corners = np.array([[0.0, 0.0], [size_m, 0.0], [0.0, size_m], [size_m, size_m]])
    xy = np.asarray(hydrophones_xyz_m, dtype=float)[:, :2]
    return float(np.max(np.hypot(*(xy[:, None, :] - corners[None]).transpose(2, 0, 1))))
