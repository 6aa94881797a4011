"""How big each located crack jump was: its opening × length, source level and magnitude.

The source of :mod:`.source` radiates p(ω) = S(ω) G(ω) with
S = ρ₁ H₁ (L D₀) U(ω) (1 − e^{iωτ})/τ / 4π: for a given jump length L and
crack speed v_c (which shape U and τ), the pressure is proportional to the
product L·D₀ of length and opening, the volume opened per unit thickness.
So each hydrophone's share of a located jump's sound, set against the
modelled sound of a jump with L·D₀ = 1 m² at the same place (the field of
:class:`.green.TransferFunction` from the located position to the
hydrophone: its spreading, its transmission loss and its seafloor paths),
gives L·D₀:

    (L·D₀)_c = √((E_c − N_c) / E₁,c),

E_c the energy of the record (high-passed as the picker does) in a window
from just before the jump's predicted first arrival at hydrophone c,
N_c the noise's energy in that window (the picker's noise level times its
length), and E₁,c the same of the modelled unit jump, made through the
recorder's anti-alias filter (:func:`.synthesis.antialias_response`). The
window ends ``window_s`` after the first arrival, or before the next
located jump's first arrival there, whichever is first. The jump's L·D₀ is
the geometric mean over its hydrophones, and its scatter between them,
the standard deviation of log₁₀, is kept. The direction of a jump is not
known from its position: the moving-crack factor is taken across the line
to each hydrophone (cos Φ = 0), the mean of its effect over directions.

From L·D₀:

- the **source level**, dB re 1 µPa at 1 m: the peak pressure of the jump's
  free-field pressure 1 m from it, in the picker's band (its high-pass and
  the recorder's anti-alias filter);
- the **moment** M₀ = (λ + 2μ) ΔV = ρ₁α₁² H₁ L D₀, N·m: a tensile crack that
  opens the volume ΔV has a moment tensor ΔV(λ δᵢⱼ + 2μ nᵢnⱼ), whose largest
  eigenvalue is (λ + 2μ) ΔV (Aki and Richards 2002, §3.3); λ + 2μ = ρ₁α₁² is
  the ice's P-wave modulus in the stack;
- the **magnitude** Mw = (2/3)(log₁₀ M₀ − 9.1), M₀ in N·m: the moment
  magnitude of Hanks and Kanamori (1979, J. Geophys. Res. 84, 2348–2350) in
  the IASPEI (2013) standard form. The break log's sizes go through the
  same formula (:func:`magnitude_of_breaks`), so the two compare.
"""
from dataclasses import dataclass
import math

import numpy as np
from scipy import signal

from .analysis import REFERENCE_PA
from .detect import Picker
from .green import TransferFunction
from .source import CrackSource, jump_rate_spectrum, moving_crack_factor
from .synthesis import antialias_response
from .traveltime import first_arrival

SIZE_COLUMNS = ("opening_length_m2", "size_scatter_log10", "source_level_db", "moment_nm",
                "magnitude")
_WINDOW_SAMPLES = 2048  # the modelled jump's window: its seafloor paths fit in
_WRAP_SUPPRESSION = 0.03


@dataclass(frozen=True)
class SizeModel:
    """What sizes are read with.

    Parameters
    ----------
    jump_length_m : float
        The length L taken for every jump, m (its sound's shape depends on
        it; a record does not tell it): the floe's mean link length, 0.55 m
        on the 30 m floe's default spacing.
    source : CrackSource
        Crack speed and roughening of the source.
    window_s : float
        How long after the first arrival the energy is taken, s: the first
        arrivals' packet, without the seafloor paths (35 ms and more later
        in 30 m of water).
    lead_s : float
        How long before the first arrival the window starts, s.
    max_scatter_log10 : float or None
        The largest scatter of log₁₀ L·D₀ between the hydrophones of a jump
        located from three picks that :func:`.catalogue.catalogue` keeps:
        three picks fix a source and leave no time to check it with, and
        three picks of different jumps of a burst (first arrivals and
        seafloor paths) always fit some place; there the amplitudes, each
        corrected for the field from that place, disagree. 0.6 (a factor
        4): of 206 jumps heard alone on three hydrophones around the 30 m
        floe at 70–90 dB (random places and directions, the floe's own
        stack and crack source: their crack's pattern and the noise make
        the scatter) the largest was 0.50, and 99 % were below 0.45
        (``benchmarks/bench_locate.py --scatter``); the tenth above them is
        for what 206 jumps do not show. A hydrophone whose gain is off by a
        factor of 15 or more (log₁₀ 15 on one channel of three is 0.55 of
        scatter) fails most such jumps: its station correction
        (:func:`station_corrections`) shows it. None: keep every jump.
    """

    jump_length_m: float = 0.55
    source: CrackSource = CrackSource()
    window_s: float = 0.006
    lead_s: float = 0.0005
    max_scatter_log10: float = 0.6

    def __post_init__(self):
        for name in ("jump_length_m", "window_s", "lead_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"SizeModel.{name} must be positive, got {value!r}")
        limit = self.max_scatter_log10
        if limit is not None and not (math.isfinite(limit) and limit > 0):
            raise ValueError(f"SizeModel.max_scatter_log10 must be positive or None, got "
                             f"{limit!r}")


def moment_nm(opening_length_m2, medium):
    """M₀ = ρ₁α₁² H₁ L D₀, N·m (see the module docstring)."""
    ice = medium.ice
    return ice.density_kg_m3 * ice.speed_m_s ** 2 * ice.thickness_m * np.asarray(
        opening_length_m2, dtype=float)


def moment_magnitude(moment):
    """Mw = (2/3)(log₁₀ M₀ − 9.1), M₀ in N·m."""
    return (2.0 / 3.0) * (np.log10(moment) - 9.1)


def magnitude_of_breaks(breaks, medium):
    """Mw of each true jump from its ``length_m × opening_m`` (``breaks.csv``)."""
    return moment_magnitude(moment_nm(breaks["length_m"] * breaks["opening_m"], medium))


def event_sizes(record, location, medium, model=SizeModel(), picker=Picker(),
                source_depth_m=None, antialias=True, return_channels=False):
    """Sizes of the located jumps of ``location`` (from :func:`.locate.locate`
    on ``record``).

    Returns a dict of arrays, the columns of :data:`SIZE_COLUMNS`, one entry
    per located jump: L·D₀ (m²), the scatter of log₁₀ L·D₀ between its
    hydrophones, the source level (dB re 1 µPa at 1 m), M₀ (N·m) and Mw;
    with ``return_channels`` also each hydrophone's log₁₀ L·D₀, (jumps,
    channels), NaN where it read none (:func:`station_corrections`).
    """
    located = location.located
    n_events = located["t0_s"].size
    if n_events == 0:
        columns = {name: np.empty(0) for name in SIZE_COLUMNS}
        n_channels = len(location.meta["hydrophones_xyz_m"])
        return (columns, np.empty((0, n_channels))) if return_channels else columns
    fs = record.fs_hz
    xyz = np.asarray(location.meta["hydrophones_xyz_m"], dtype=float)
    h = medium.ice.thickness_m / 2.0 if source_depth_m is None else float(source_depth_m)
    sos = picker.band(fs)
    filtered = signal.sosfilt(sos, record.channels, axis=1)
    unit, unit_peak = _unit_jump(medium, fs, model, sos, antialias)
    ranges = np.hypot(located["x_m"][:, None] - xyz[None, :, 0],
                      located["y_m"][:, None] - xyz[None, :, 1])        # (events, channels)
    arrivals = located["t0_s"][:, None] + np.column_stack(
        [first_arrival(medium, ranges[:, c], xyz[c, 2], h)[0] for c in range(xyz.shape[0])])
    modelled = _modelled_energy(unit, medium, h, xyz, ranges, arrivals - located["t0_s"][:, None],
                                fs, model, sos)
    lead, length = int(round(model.lead_s * fs)), int(round(model.window_s * fs))
    start = np.round((arrivals - record.t_s[0]) * fs).astype(int) - lead
    # A window ends where the next located jump's starts on its channel.
    following = np.full(start.shape, np.iinfo(np.int64).max)
    for c in range(xyz.shape[0]):
        order = np.argsort(start[:, c], kind="stable")
        following[order[:-1], c] = start[order[1:], c]
    stop = np.minimum(start + lead + length, following)
    noise = location.picks.noise_pa2
    log_size = np.full((n_events, xyz.shape[0]), np.nan)
    for e, members in enumerate(location.members):
        for c in np.unique(location.picks.channel[members]):
            lo, hi = max(start[e, c], 0), min(stop[e, c], filtered.shape[1])
            if hi - lo < lead + 2:
                continue
            excess = np.sum(filtered[c, lo:hi] ** 2) - noise[c] * (hi - lo)
            unit_energy = modelled[e, c, hi - lo - 1]
            if excess > 0 and unit_energy > 0:
                log_size[e, c] = 0.5 * np.log10(excess / unit_energy)
    with np.errstate(invalid="ignore"):
        size = 10 ** np.nanmean(log_size, axis=1)
        scatter = np.nanstd(log_size, axis=1)
    moment = moment_nm(size, medium)
    columns = {"opening_length_m2": size, "size_scatter_log10": scatter,
               "source_level_db": 20 * np.log10(size * unit_peak / REFERENCE_PA),
               "moment_nm": moment, "magnitude": moment_magnitude(moment)}
    return (columns, log_size) if return_channels else columns


def station_corrections(log_sizes, min_channels=3):
    """How much larger each hydrophone reads the jumps than the others do,
    log₁₀ (a station correction, as seismology's magnitude scales keep).

    For each channel, the median over the jumps it read (among those read on
    ``min_channels`` channels or more) of its log₁₀ L·D₀ less the median of
    the other channels'; NaN where it read none. A hydrophone whose gain is
    off by a factor g reads about log₁₀ g more than the rest, and the medians
    keep it from moving the others' much; the jumps' own directions and
    lengths scatter each difference by about the sizes' scatter (0.16–0.18
    in log₁₀), which the median over many jumps averages down.
    ``log_sizes``: (jumps, channels), from :func:`event_sizes`.
    """
    log_sizes = np.asarray(log_sizes, dtype=float)
    log_sizes = log_sizes[np.isfinite(log_sizes).sum(axis=1) >= min_channels]
    corrections = np.full(log_sizes.shape[1], np.nan)
    for c in range(log_sizes.shape[1]):
        others = np.delete(log_sizes, c, axis=1)
        rows = np.isfinite(log_sizes[:, c]) & np.isfinite(others).any(axis=1)
        if rows.any():
            with np.errstate(all="ignore"):
                rest = np.nanmedian(others[rows], axis=1)
            corrections[c] = np.median(log_sizes[rows, c] - rest)
    return corrections


def _unit_jump(medium, fs, model, sos, antialias):
    """The spectrum of a jump with L·D₀ = 1 m² on the window's complex
    frequencies (as :mod:`.synthesis` makes them), and the peak of its
    free-field pressure at 1 m in the picker's band, Pa."""
    dt = 1.0 / fs
    freq = np.fft.rfftfreq(_WINDOW_SAMPLES, dt)
    damping = math.log(1.0 / _WRAP_SUPPRESSION) / (_WINDOW_SAMPLES * dt)
    omega = 2.0 * np.pi * freq + 1j * damping
    length = model.jump_length_m
    spectrum = (jump_rate_spectrum(omega, length, 1.0 / length, medium, model.source)
                * moving_crack_factor(omega, length / model.source.crack_speed_m_s))
    if antialias:
        spectrum = spectrum * antialias_response(omega, fs)
    free_field = _samples(spectrum, damping, dt)
    peak = float(np.abs(signal.sosfilt(sos, free_field)).max())
    return (freq, omega, damping, spectrum), peak


def _samples(spectrum, damping, dt):
    """Time samples of a spectrum on the complex frequencies (this package's
    exp(−iωt) convention: numpy's transform is its conjugate)."""
    window = np.fft.irfft(np.conj(spectrum), n=_WINDOW_SAMPLES) / dt
    return window * np.exp(damping * np.arange(_WINDOW_SAMPLES) * dt)


def _modelled_energy(unit, medium, h, xyz, ranges, travel, fs, model, sos):
    """Energy of the unit jump's high-passed pressure at each (event,
    channel), summed from the window's start over 1, 2, … samples,
    Pa²·samples: (events, channels, window samples)."""
    freq, omega, damping, spectrum = unit
    dt = 1.0 / fs
    lead, length = int(round(model.lead_s * fs)), int(round(model.window_s * fs))
    energy = np.zeros(ranges.shape + (lead + length,))
    for depth in np.unique(xyz[:, 2]):
        channels = np.flatnonzero(xyz[:, 2] == depth)
        r = np.maximum(ranges[:, channels].ravel(), 1e-3)
        field = TransferFunction(medium, freq, h, depth, max_range_m=float(r.max()),
                                 damping_per_s=damping).for_ranges(r.size)
        pressure = np.fft.irfft(np.conj(field(r) * spectrum[:, None]).T, n=_WINDOW_SAMPLES,
                                axis=1) / dt
        pressure *= np.exp(damping * np.arange(_WINDOW_SAMPLES) * dt)
        pressure = signal.sosfilt(sos, pressure, axis=1)
        at = np.round(travel[:, channels].ravel() * fs).astype(int) - lead
        rows = np.arange(r.size)[:, None]
        cols = np.clip(at[:, None] + np.arange(lead + length)[None, :], 0, _WINDOW_SAMPLES - 1)
        energy[:, channels] = np.cumsum(pressure[rows, cols] ** 2, axis=1).reshape(
            ranges.shape[0], channels.size, -1)
    return energy
