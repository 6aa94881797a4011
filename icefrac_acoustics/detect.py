"""Arrivals on each channel of a record: STA/LTA triggers and AIC onset picks.

Per channel, the record is high-passed (a causal Butterworth, so that no
filter ringing comes before an onset), and its energy is averaged over a short
window (STA) and over a long one just before it (LTA). A trigger needs both

- STA/LTA ≥ ``trigger_ratio``: a rise above what came just before (this also
  finds a jump in the reverberation of an earlier one), and
- STA ≥ ``noise_db`` above the channel's noise level, the median STA over the
  whole record (the record's own noise: crack jumps fill a small part of
  it), or, for a record with no noise, ``dynamic_range_db`` below its
  loudest STA (as a recorder's own noise would).

Each trigger is picked to a fraction of a sample by Akaike's information
criterion on a window around it: the onset k that best splits the window into
two stretches of different variance, AIC(k) = k log σ²(x₀…x_k) +
(N − k − 1) log σ²(x_{k+1}…x_N) (Maeda 1985, J. Seismol. Soc. Japan 38,
365–379), refined by a parabola through the minimum. AIC is −2 log L of the
two-variance model up to a constant, so its rise by 1 on either side of the
minimum bounds a 68 % interval: half its width is the pick's standard error.
"""
from dataclasses import dataclass

import numpy as np
from scipy import signal


@dataclass(frozen=True)
class Picker:
    """Settings of the trigger and the picker (times in s, levels in dB).

    Parameters
    ----------
    highpass_hz : float
        Corner of the causal 4th-order Butterworth high-pass, Hz: below it
        the sea's noise rises and a crack jump has little energy.
    sta_s, lta_s : float
        Short and long averaging windows, s: the STA spans a jump's first
        cycles, the LTA some tens of milliseconds before it.
    trigger_ratio : float
        STA/LTA that triggers (energy ratio).
    noise_db : float
        How far the STA must rise above the channel's noise level, dB (at the
        trigger and just after the onset picked).
    detrigger_ratio : float
        STA/LTA below which a trigger ends and the next may start.
    dynamic_range_db : float
        For a record without noise: the noise level taken this far below the
        loudest STA, dB.
    aic_before_s, aic_after_s : float
        The AIC window around a trigger, s.
    max_sigma_s : float
        A pick whose standard error exceeds this is dropped, s: AIC found no
        clear onset, and such a pick could not check a location.
    """

    highpass_hz: float = 1000.0
    sta_s: float = 0.002
    lta_s: float = 0.05
    trigger_ratio: float = 4.0
    noise_db: float = 10.0
    detrigger_ratio: float = 1.5
    dynamic_range_db: float = 50.0
    aic_before_s: float = 0.008
    aic_after_s: float = 0.0015
    max_sigma_s: float = 0.001

    def __post_init__(self):
        for name in ("highpass_hz", "sta_s", "lta_s", "aic_before_s", "aic_after_s",
                     "max_sigma_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"Picker.{name} must be positive, got {value!r}")
        if not self.trigger_ratio > self.detrigger_ratio >= 1.0:
            raise ValueError("Picker: need trigger_ratio > detrigger_ratio >= 1, got "
                             f"{self.trigger_ratio!r} and {self.detrigger_ratio!r}")


@dataclass
class Picks:
    """Onsets picked on the channels of a record, in time order.

    Attributes
    ----------
    channel : ndarray of int
    time_s : ndarray
        Onset time, s.
    sigma_s : ndarray
        Its standard error, s.
    snr_db : ndarray
        Peak STA in the two STA windows after the onset over the channel's
        noise level, dB (at least ``noise_db``: a pick below it is dropped).
    noise_pa2 : ndarray
        Each channel's noise level (median STA), Pa².
    """

    channel: np.ndarray
    time_s: np.ndarray
    sigma_s: np.ndarray
    snr_db: np.ndarray
    noise_pa2: np.ndarray

    def __len__(self):
        return self.time_s.size


def pick_record(record, picker=Picker()):
    """Trigger and pick every channel of ``record``; return :class:`Picks`."""
    fs = record.fs_hz
    if picker.highpass_hz >= 0.5 * fs:
        raise ValueError(f"Picker.highpass_hz = {picker.highpass_hz} Hz is not below the "
                         f"Nyquist frequency {0.5 * fs} Hz")
    sos = signal.butter(4, picker.highpass_hz, "highpass", fs=fs, output="sos")
    filtered = signal.sosfilt(sos, record.channels, axis=1)
    found, noise = [], []
    for channel, x in enumerate(filtered):
        times, sigmas, snrs, level = _pick_channel(x, record.t_s[0], fs, picker)
        found.append((np.full(times.size, channel), times, sigmas, snrs))
        noise.append(level)
    channel, time, sigma, snr = (np.concatenate(parts) for parts in zip(*found))
    order = np.argsort(time, kind="stable")
    return Picks(channel=channel[order], time_s=time[order], sigma_s=sigma[order],
                 snr_db=snr[order], noise_pa2=np.array(noise))


def sta_lta(x, fs_hz, sta_s, lta_s):
    """STA and the LTA of the window just before it, Pa², at every sample
    (the STA window ends at the sample; both are 0 before they are full)."""
    n_sta, n_lta = max(1, int(round(sta_s * fs_hz))), max(1, int(round(lta_s * fs_hz)))
    energy = np.concatenate([[0.0], np.cumsum(x * x)])
    n = np.arange(x.size)
    sta = (energy[n + 1] - energy[np.maximum(n + 1 - n_sta, 0)]) / n_sta
    lta_end = np.maximum(n + 1 - n_sta, 0)
    lta = (energy[lta_end] - energy[np.maximum(lta_end - n_lta, 0)]) / n_lta
    return sta, lta


def _pick_channel(x, t_first, fs, picker):
    sta, lta = sta_lta(x, fs, picker.sta_s, picker.lta_s)
    full = sta[int(round((picker.sta_s + picker.lta_s) * fs)):]
    noise = float(np.median(full)) if full.size else 0.0
    noise = max(noise, float(sta.max(initial=0.0)) * 10 ** (-picker.dynamic_range_db / 10))
    if noise <= 0:  # a silent channel
        return np.empty(0), np.empty(0), np.empty(0), 0.0
    ratio = sta / np.maximum(lta, noise)
    loud = sta >= noise * 10 ** (picker.noise_db / 10)
    # A trigger is the first "on" sample after the last "off" one that
    # followed the previous trigger.
    on = np.flatnonzero((ratio >= picker.trigger_ratio) & loud)
    off = np.flatnonzero(ratio < picker.detrigger_ratio)
    triggers, armed_from = [], 0
    while True:
        i = np.searchsorted(on, armed_from)
        if i == on.size:
            break
        triggers.append(int(on[i]))
        j = np.searchsorted(off, on[i])
        if j == off.size:
            break
        armed_from = off[j]
    before, after = int(round(picker.aic_before_s * fs)), int(round(picker.aic_after_s * fs))
    n_sta = max(1, int(round(picker.sta_s * fs)))
    times, sigmas, snrs = [], [], []
    for n in triggers:
        # The STA window that crossed ends at n: the onset lies within it.
        lo, hi = max(n - n_sta - before, 0), min(n + after, x.size)
        onset, sigma = aic_pick(x[lo:hi], noise)
        if onset is None:
            continue
        at = lo + int(onset)
        peak = sta[at:at + 2 * n_sta + 1].max()
        if peak < noise * 10 ** (picker.noise_db / 10) or sigma / fs > picker.max_sigma_s:
            continue  # no clear onset where the energy rose
        times.append(t_first + (lo + onset) / fs)
        sigmas.append(sigma / fs)
        snrs.append(10 * np.log10(peak / noise))
    return np.array(times), np.array(sigmas), np.array(snrs), noise


def aic_pick(x, noise=0.0, margin=4):
    """Onset in a window by Akaike's information criterion.

    ``noise`` (the channel's noise level, Pa²) is added to both variances:
    no stretch of a record is quieter than its noise, and without it a
    record that is exactly silent before the onset (a synthetic one) would
    put the onset at its first non-zero sample, however faint.
    Returns (onset, sigma) in samples from the window's start (fractional),
    or (None, None) if the window is too short; see the module docstring.
    """
    n = x.size
    if n < 2 * margin + 3:
        return None, None
    k = np.arange(margin, n - margin)
    energy = np.concatenate([[0.0], np.cumsum(x * x)])
    total = np.concatenate([[0.0], np.cumsum(x)])
    # Variances of x[:k] and x[k:] from running sums.
    var_before = (energy[k] - total[k] ** 2 / k) / k
    var_after = ((energy[n] - energy[k]) - (total[n] - total[k]) ** 2 / (n - k)) / (n - k)
    floor = max(noise, np.finfo(float).tiny)
    aic = (k * np.log(np.maximum(var_before, 0.0) + floor)
           + (n - k - 1) * np.log(np.maximum(var_after, 0.0) + floor))
    best = int(np.argmin(aic))
    onset = float(k[best])
    if 0 < best < aic.size - 1:
        curvature = aic[best - 1] - 2 * aic[best] + aic[best + 1]
        if curvature > 0:
            onset += 0.5 * (aic[best - 1] - aic[best + 1]) / curvature
    within = np.flatnonzero(aic <= aic[best] + 1.0)
    sigma = max(0.5 * (k[within[-1]] - k[within[0]]), 0.5)
    return onset, sigma
