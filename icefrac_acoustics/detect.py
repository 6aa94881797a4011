"""Arrivals on each channel of a record: energy-ratio triggers and AIC onset picks.

Per channel, the record is high-passed (a causal Butterworth, so that no
filter ringing comes before an onset), and at each sample the mean energy of
the next ``sta_s`` (the STA) is set against that of the ``before_s`` before
it: an energy ratio (ObsPy's ``energy_ratio``, here with a floor). A trigger
(ObsPy's ``trigger_onset``: on at ``trigger_ratio``, off below
``detrigger_ratio``) needs both

- the ratio ≥ ``trigger_ratio``: a rise above what came just before; with
  the short default window a jump in the decaying sound of another rises
  above it, and so do the jump's own seafloor paths, which association
  (:mod:`.locate`) recognises; and
- the STA ≥ ``noise_db`` above the channel's noise level, the median STA over
  the whole record (the record's own noise: crack jumps fill a small part of
  it), or, for a record with no noise, ``dynamic_range_db`` below its
  loudest STA (as a recorder's own noise would).

Where a source that other channels' picks place predicts an onset that no
trigger found, :func:`pick_near` picks it in the window the prediction
gives, to a lower level (:mod:`.locate`, guided picks).

Each trigger is picked to a fraction of a sample by Akaike's information
criterion on a window before the trigger's steepest rise (and after the pick
before it): the onset k that best splits the window into two stretches of
different variance (where that is no onset, as where the sound of an earlier
jump in the window began, AIC can look again after it, up to the steepest
rise: ``Picker.aic_again``),
AIC(k) = k log σ²(x₀…x_k) + (N − k − 1) log σ²(x_{k+1}…x_N)
(Maeda 1985, J. Seismol. Soc. Japan 38, 365–379), refined by a parabola
through the minimum. AIC is −2 log L of the two-variance model up to a
constant, so its rise by 1 on either side of the minimum bounds a 68 %
interval: half its width is AIC's standard error.

That error is the onset's if the onset is sharp. A jump's first arrival
through the ice is not: a weak lateral wave, then the packet a fraction of a
millisecond to a millisecond later, growing over about ``emergence_s``.
What of it lies below the level it comes in (the noise, or the sound of
another jump) cannot be seen, so the pick comes late, by about
``emergence_s`` × 10^(−rise/20), rise the pick's peak over the STA just
before it in dB (``rise_db``): measured on the 30 m floe's record in the
paper's fluid ice at four and eight hydrophones, 70–90 dB of noise, the
median lateness runs from 0.09 ms (rise 40–60 dB) to 0.5 ms (10–16 dB)
(``benchmarks/bench_locate.py --picks``). That term is added to the pick's
standard error in quadrature. In elastic ice the onsets are sharper (0.07 to
0.15 ms late above 10 dB of rise), and the term overstates their error.
"""
from dataclasses import dataclass, replace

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
    lowpass_hz : float
        Corner of a causal 4th-order Butterworth low-pass, Hz, for records
        that reach above it: those sampled faster than 2.5 × this (the
        synthesis's anti-alias filter, at 0.4 fs, bounds the band of the
        others). 8 kHz is the band of a record at 20 kHz, the rate these
        settings were measured at. Through the high-pass alone a record at
        48 kHz holds flat noise to 24 kHz, 4 dB more than one at 20 kHz, and
        no more of a jump (:meth:`band`).
    sta_s : float
        Averaging window of the STA, s: a jump's first cycles.
    before_s : float
        The window before it that the STA is set against, s: as short as
        the STA, a jump in the decaying sound of another rises above it (and
        so do seafloor paths); tens of milliseconds, as a long-term average,
        only sound out of quiet triggers.
    trigger_ratio : float
        That ratio (of energies) which triggers.
    noise_db : float
        How far the STA must rise above the channel's noise level, dB (at the
        trigger and just after the onset picked).
    detrigger_ratio : float
        The ratio below which a trigger ends and the next may start.
    dynamic_range_db : float
        For a record without noise: the noise level taken this far below the
        loudest STA, dB.
    aic_before_s, aic_after_s : float
        The AIC window around a trigger, s.
    max_sigma_s : float
        A pick whose standard error exceeds this is dropped, s: AIC found no
        clear onset, and such a pick could not check a location.
    min_rise_db : float
        A pick whose peak is less than this above the STA just before it
        is dropped, dB: it is no onset, but a swell within sound already
        there.
    emergence_s : float
        The time a jump's first arrival takes to grow from nothing to its
        peak, s: what of it lies below the level it comes in (noise, or the
        sound of another jump) is not seen, so a pick comes late by up to
        this times the amplitude ratio of that level to the peak; that is
        added to the pick's standard error (see the module docstring).
    guided_noise_db : float
        How far the STA must rise above the channel's noise, dB, for an onset
        picked where a source that other channels place predicts one
        (:func:`pick_near`): the trigger's ratio (6 dB), where no trigger is
        asked for.
    aic_again : bool
        Where AIC's onset in a trigger's window is no onset (the start of
        an earlier jump's sound in the window, where nothing rises; or too
        weak, or unclear), look again after it, up to the steepest rise: a
        jump in the sound of a burst is picked. The catalogue's picker does
        (:data:`CATALOGUE_PICKER`); without it such a trigger is dropped, as
        the identification's features (``icefrac_study.features``) are
        measured.
    """

    highpass_hz: float = 1000.0
    lowpass_hz: float = 8000.0
    sta_s: float = 0.002
    before_s: float = 0.002
    trigger_ratio: float = 4.0
    noise_db: float = 10.0
    detrigger_ratio: float = 1.5
    dynamic_range_db: float = 50.0
    aic_before_s: float = 0.008
    aic_after_s: float = 0.0015
    max_sigma_s: float = 0.001
    min_rise_db: float = 3.0
    emergence_s: float = 0.003
    guided_noise_db: float = 6.0
    aic_again: bool = False

    def __post_init__(self):
        for name in ("highpass_hz", "lowpass_hz", "sta_s", "before_s", "aic_before_s",
                     "aic_after_s", "max_sigma_s", "emergence_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"Picker.{name} must be positive, got {value!r}")
        if not (np.isfinite(self.guided_noise_db) and self.guided_noise_db >= 0):
            raise ValueError(f"Picker.guided_noise_db must be zero or positive (dB), got "
                             f"{self.guided_noise_db!r}")
        if not self.trigger_ratio > self.detrigger_ratio >= 1.0:
            raise ValueError("Picker: need trigger_ratio > detrigger_ratio >= 1, got "
                             f"{self.trigger_ratio!r} and {self.detrigger_ratio!r}")
        if not self.lowpass_hz > self.highpass_hz:
            raise ValueError(f"Picker.lowpass_hz ({self.lowpass_hz!r} Hz) must exceed "
                             f"highpass_hz ({self.highpass_hz!r} Hz)")

    def windows(self, fs_hz):
        """The STA's window and the energy ratio's window before, in samples
        at ``fs_hz`` (at least one each)."""
        return (max(1, int(round(self.sta_s * fs_hz))),
                max(1, int(round(self.before_s * fs_hz))))

    def band(self, fs_hz):
        """The causal filter a record sampled at ``fs_hz`` is heard through
        (second-order sections): the high-pass, and the low-pass where the
        record reaches above ``lowpass_hz`` (fs above 2.5 × it)."""
        if self.highpass_hz >= 0.5 * fs_hz:
            raise ValueError(f"Picker.highpass_hz = {self.highpass_hz} Hz is not below the "
                             f"Nyquist frequency {0.5 * fs_hz} Hz")
        if 0.4 * fs_hz > self.lowpass_hz:
            return signal.butter(4, [self.highpass_hz, self.lowpass_hz], "bandpass",
                                 fs=fs_hz, output="sos")
        return signal.butter(4, self.highpass_hz, "highpass", fs=fs_hz, output="sos")


#: The attributes of :class:`Picks` that hold a value per pick.
_PER_PICK = ("channel", "time_s", "sigma_s", "snr_db", "rise_db", "guided")

#: The picker of the acoustic-emission catalogue (:func:`.locate.locate`).
CATALOGUE_PICKER = Picker(aic_again=True)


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
    rise_db : ndarray
        The same peak over the STA just before the onset (or the noise
        level, if higher), dB: how far the onset rose above what it came in,
        which is less than ``snr_db`` for a jump in the sound of another.
    noise_pa2 : ndarray
        Each channel's noise level (median STA), Pa².
    level_db : ndarray, (channels, samples)
        The STA over the noise level at every sample, dB (float32).
    t_first_s, fs_hz : float
        Time of the first sample, s, and the sampling rate, Hz.
    sta_samples : int
        The STA's window, samples.
    filtered_pa : ndarray, (channels, samples)
        The record through the picker's band (:meth:`Picker.band`), Pa.
    guided : ndarray of bool
        The picks made where a source heard on other channels predicted
        them (:func:`pick_near`), not by a trigger.
    """

    def level_after(self, channel, time_s):
        """The STA over the noise, dB, in the STA window that starts at
        ``time_s`` (an array) on ``channel``."""
        at = np.round((np.asarray(time_s) - self.t_first_s) * self.fs_hz).astype(int)
        return self.level_db[channel, np.clip(at + self.sta_samples - 1, 0,
                                              self.level_db.shape[1] - 1)]

    channel: np.ndarray
    time_s: np.ndarray
    sigma_s: np.ndarray
    snr_db: np.ndarray
    rise_db: np.ndarray
    noise_pa2: np.ndarray
    level_db: np.ndarray = None
    t_first_s: float = 0.0
    fs_hz: float = 1.0
    sta_samples: int = 1
    filtered_pa: np.ndarray = None
    guided: np.ndarray = None

    def __post_init__(self):
        if self.guided is None:
            self.guided = np.zeros(self.time_s.size, dtype=bool)

    def __len__(self):
        return self.time_s.size

    def subset(self, index):
        """The picks at ``index`` (in time order), on the same record."""
        return replace(self, **{name: getattr(self, name)[index] for name in _PER_PICK})

    def with_guided(self, channel, time_s, sigma_s, snr_db, rise_db):
        """These picks and the guided ones given (:func:`pick_near`), in time order."""
        added = (channel, time_s, sigma_s, snr_db, rise_db, np.ones(len(time_s), dtype=bool))
        merged = {name: np.concatenate([getattr(self, name),
                                        np.asarray(new, dtype=getattr(self, name).dtype)])
                  for name, new in zip(_PER_PICK, added)}
        order = np.argsort(merged["time_s"], kind="stable")
        return replace(self, **{name: values[order] for name, values in merged.items()})


def pick_record(record, picker=Picker()):
    """Trigger and pick every channel of ``record``; return :class:`Picks`."""
    fs = record.fs_hz
    filtered = signal.sosfilt(picker.band(fs), record.channels, axis=1)
    found, noise = [], []
    level = np.empty(filtered.shape, dtype=np.float32)
    for channel, x in enumerate(filtered):
        *columns, floor, sta = _pick_channel(x, record.t_s[0], fs, picker)
        found.append((np.full(columns[0].size, channel), *columns))
        noise.append(floor)
        level[channel] = 10 * np.log10(np.maximum(sta, 1e-30) / max(floor, 1e-30))
    channel, time, sigma, snr, rise = (np.concatenate(parts) for parts in zip(*found))
    order = np.argsort(time, kind="stable")
    return Picks(channel=channel[order], time_s=time[order], sigma_s=sigma[order],
                 snr_db=snr[order], rise_db=rise[order], noise_pa2=np.array(noise),
                 level_db=level, t_first_s=float(record.t_s[0]), fs_hz=fs,
                 sta_samples=picker.windows(fs)[0], filtered_pa=filtered)


def pick_near(picks, channel, start_s, end_s, after_s=-np.inf, picker=CATALOGUE_PICKER):
    """An onset on ``channel`` between ``start_s`` and ``end_s`` (s), where a
    source placed by the picks of other channels predicts one, and after
    ``after_s`` (the channel's pick before).

    No trigger is asked for: the window is the prediction's. The onset is
    AIC's on the window and an STA window either side (the trigger's 8 ms
    before its steepest rise would reach back to an earlier sound's start),
    before the steepest rise of the energy ratio in the window; it must lie
    in the window, rise ``picker.min_rise_db`` above what came before and
    ``picker.guided_noise_db`` above the noise, and its standard error is a
    trigger's pick's (:func:`pick_record`). Returns (time (s), standard
    error (s), SNR (dB), rise (dB)), or None.
    """
    fs, x = picks.fs_hz, picks.filtered_pa[channel]
    noise = float(picks.noise_pa2[channel])
    if noise <= 0:
        return None
    n_sta, n_before = picker.windows(fs)
    lo = max(int(np.floor((start_s - picks.t_first_s) * fs)), 0)
    hi = min(int(np.ceil((end_s - picks.t_first_s) * fs)) + 1, x.size)
    if hi <= lo:
        return None
    # the window, and what the STA, the ratio and AIC read about it: AIC from
    # an STA window before it (what the onset rises out of) to one after
    first = max(lo - n_sta - n_before, 0)
    last = min(hi + 3 * n_sta + 1, x.size)
    part = x[first:last]
    sta = short_term_average(part, fs, picker.sta_s)
    ratio, _ = energy_ratio(part, n_sta, n_before, noise)
    rise = lo - first + int(np.argmax(ratio[lo - first:hi - first]))
    previous = max(int(np.floor((after_s - picks.t_first_s) * fs)) + 1 - first, 0) \
        if np.isfinite(after_s) else 0
    onset = _onset(part, sta, noise, max(lo - first - n_sta, previous),
                   min(hi - first + n_sta, part.size), rise,
                   noise * 10 ** (picker.guided_noise_db / 10), n_sta, fs, picker)
    if onset is None:
        return None
    _, time, sigma, peak, rise_db = onset
    time += picks.t_first_s + first / fs
    if not start_s <= time <= end_s:
        return None
    return time, sigma, 10 * np.log10(peak / noise), rise_db


def short_term_average(x, fs_hz, sta_s):
    """Mean of x² over the ``sta_s`` ending at each sample (over what there
    is at the start), Pa²."""
    n_sta = max(1, int(round(sta_s * fs_hz)))
    energy = np.concatenate([[0.0], np.cumsum(x * x)])
    n = np.arange(x.size)
    start = np.maximum(n + 1 - n_sta, 0)
    return (energy[n + 1] - energy[start]) / (n + 1 - start)


def energy_ratio(x, n_after, n_before, floor):
    """The mean of x² over the ``n_after`` samples from each sample on, over
    its mean over the ``n_before`` samples before it (never below
    ``floor``); and the first of the two. ObsPy's ``energy_ratio`` (there
    both windows are one length) with a floor: a synthetic record is exactly
    silent between its jumps."""
    energy = np.concatenate([[0.0], np.cumsum(x * x)])
    n = np.arange(x.size)
    after = np.zeros(x.size)
    full = n + n_after <= x.size
    after[full] = (energy[n[full] + n_after] - energy[n[full]]) / n_after
    before = np.full(x.size, np.inf)
    ready = n >= n_before
    before[ready] = (energy[n[ready]] - energy[n[ready] - n_before]) / n_before
    return after / np.maximum(before, floor), after


def _pick_channel(x, t_first, fs, picker):
    n_sta, n_before = picker.windows(fs)
    sta = short_term_average(x, fs, picker.sta_s)
    full = sta[n_sta:]
    noise = float(np.median(full)) if full.size else 0.0
    noise = max(noise, float(sta.max(initial=0.0)) * 10 ** (-picker.dynamic_range_db / 10))
    if noise <= 0:  # a silent channel
        return np.empty(0), np.empty(0), np.empty(0), np.empty(0), 0.0, sta
    loud = noise * 10 ** (picker.noise_db / 10)
    ratio, after = energy_ratio(x, n_sta, n_before, noise)
    # Where what follows is not loud enough a trigger may end but not start.
    ratio = np.where(after >= loud, ratio, np.minimum(ratio, np.nextafter(picker.trigger_ratio, 0)))
    before, margin = int(round(picker.aic_before_s * fs)), int(round(picker.aic_after_s * fs))
    times, sigmas, snrs, rises = [], [], [], []
    previous = 0
    # Imported here: ObsPy takes a second and 40 MiB to import, and every floe
    # run's YADE imports this package to write its record but never picks.
    from obspy.signal.trigger import trigger_onset
    for on, off in trigger_onset(ratio, picker.trigger_ratio, picker.detrigger_ratio):
        # The energy rose most where the ratio peaks; the onset lies before
        # that and after the pick before (a jump in the sound of another is
        # not picked at the other's onset).
        rise = on + int(np.argmax(ratio[on:off + 1]))
        onset = _onset(x, sta, noise, max(rise - before, previous, 0),
                       min(rise + n_sta + margin, x.size), rise, loud, n_sta, fs, picker)
        if onset is None:
            continue  # no clear onset where the energy rose
        at, time, sigma, peak, rise_db = onset
        previous = at + 1
        times.append(t_first + time)
        sigmas.append(sigma)
        snrs.append(10 * np.log10(peak / noise))
        rises.append(rise_db)
    return np.array(times), np.array(sigmas), np.array(snrs), np.array(rises), noise, sta


def _onset(x, sta, noise, lo, hi, rise, loud, n_sta, fs, picker):
    """The onset AIC finds in samples ``lo`` to ``hi``, before the steepest
    rise at sample ``rise`` (see the module docstring), held to a peak STA
    (over ``n_sta``-sample windows) of ``loud`` (Pa²): (sample, time from the
    first sample (s), standard error (s), peak STA (Pa²), rise (dB)), or None
    where there is no clear one."""
    while True:
        onset, sigma = aic_pick(x[lo:hi], noise)
        if onset is None:
            return None
        at = lo + int(onset)
        peak = sta[at:at + 2 * n_sta + 1].max()
        rise_db = 10 * np.log10(peak / max(sta[at], noise))
        if peak >= loud and sigma / fs <= picker.max_sigma_s and rise_db >= picker.min_rise_db:
            break
        if not picker.aic_again or at >= rise:
            return None
        # No onset there, but where the sound of an earlier jump in the
        # window began (the greatest change of variance in it): the onset
        # that triggered lies after it, and AIC looks again there.
        lo = at + 1
    sigma = np.hypot(sigma / fs, picker.emergence_s * 10 ** (-rise_db / 20))
    return at, (lo + onset) / fs, sigma, peak, rise_db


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
