"""Crack jumps → pressure history at one hydrophone or an array (paper's eqs. 9 and 12).

Each jump's pressure spectrum p(ω) = S(ω) G(ω) (source factor from
:mod:`.source`, field from :mod:`.green`) is turned into a short time window
that starts just before the earliest possible arrival, and the windows are
added into the record at their times (overlap-add). What a jump radiates
whoever hears it (:func:`.source.jump_rate_spectrum`) is computed once per
jump; what depends on the hydrophone (the field at its range, the moving
crack's directivity, the delay) once per jump and hydrophone. The field comes
from one wavenumber integral for all hydrophone depths
(:class:`.wavenumber.WavenumberIntegral`: its kernel evaluated once per
frequency), summed at each jump's own range, or, when there are more ranges
than its range grid has points, interpolated from that grid (one Bessel table
for every depth and hydrophone, one table of the field per depth). Per jump
and hydrophone there remain an interpolation, the directivity and the delay,
the window's inverse FFT and its addition into the record, all in one
compiled loop (:func:`.windows.pair_records`) over all the hydrophones at a
depth at once, each pair's spectrum and window kept in cache.
"""
from dataclasses import asdict, dataclass, field
import math
import os
import time
import warnings

import numpy as np
import pyfftw
import scipy

from ._version import __version__
from .events import jump_directions, read_breaks, validate_breaks
from .green import FluidIceMonopole, stationary_phase
from .plate import ElasticIceSource
from .hydrophones import check_in_water, hydrophone_array
from .progress import Progress
from .source import (CrackSource, crack_azimuthal_weight, crack_normals, directivity_times,
                     jump_rate_spectrum, uniform_phasor)
from .wavenumber import WavenumberIntegral, lagrange_weights
from .fftw import WindowTransform
from .windows import end_to_end, pair_records

# Samples the window starts before the earliest possible arrival, so that the
# band-limited onset is not cut.
_LEAD_SAMPLES = 32
_BATCH = 256  # jumps whose windows are made together
# Jumps whose emission spectra numpy computes at once: its temporaries (2 MB
# at 20 kHz and 0.2 s windows) stay in the cache and in the process's heap,
# where 256 at once (8 MB each) went back to the system at each free and
# were faulted in again, 1,000 jumps' emission taking 30 to 110 ms.
_EMISSION_ROWS = 64
# What of a jump's response outlives its window comes back onto the window's
# start at most this much weakened (see the complex frequency in synthesize).
_WRAP_SUPPRESSION = 0.03
# The longest window the elastic plate's contour was checked for (damping 8.8/s).
_ELASTIC_WINDOW_S = 0.41


@dataclass
class Record:
    """A synthesised hydrophone record, one channel or several.

    Attributes
    ----------
    t_s : ndarray
        Sample times, s.
    p_pa : ndarray
        Acoustic pressure, Pa: (samples,) for one hydrophone given as
        (x, y, z), (channels, samples) for an array.
    fs_hz : float
        Sampling rate, Hz.
    meta : dict
        Inputs, model, window, timings (s) and anything the run had to decide.
    hydrophones_xyz_m : ndarray or None
        (channels, 3) hydrophone positions, m (floe x, y and depth z).
    """

    t_s: np.ndarray
    p_pa: np.ndarray
    fs_hz: float
    meta: dict = field(default_factory=dict)
    hydrophones_xyz_m: np.ndarray = None

    @property
    def channels(self):
        """The pressure as (channels, samples), also for a one-channel record."""
        return np.atleast_2d(self.p_pa)


def antialias_response(omega_rad_s, fs_hz, order=8, corner_fraction=0.4):
    """Causal Butterworth low-pass of a recorder's anti-alias filter.

    A record is the pressure as a digitiser sees it: band-limited below the
    Nyquist frequency. A causal filter keeps the onset causal; cutting the
    spectrum bare at Nyquist would ring before each arrival. H(s) with
    s = −iω, the Laplace variable of the exp(−iωt) convention; ω may be complex.
    """
    s = -1j * np.asarray(omega_rad_s) / (2.0 * np.pi * corner_fraction * fs_hz)
    poles = np.exp(1j * np.pi * (2 * np.arange(1, order + 1) + order - 1) / (2 * order))
    return np.prod(-poles[:, None] / (s[None, :] - poles[:, None]), axis=0)


def synthesize(events, medium, hydrophone_xyz_m, fs_hz=20000.0, duration_s=None,
               model="exact", source=CrackSource(), source_depth_m=None, window_s=0.2,
               antialias=True, progress=True, fields=None, max_range_m=None):
    """Pressure history at one hydrophone or an array from a table of crack jumps.

    Parameters
    ----------
    events : mapping or path-like
        Crack jumps with the columns of ``breaks.csv`` (see :mod:`.events`);
        a path is read with :func:`.events.read_breaks`.
    medium : Medium
        The ice–water–seafloor stack. With fluid ice (the paper's) each jump
        is a monopole; with elastic ice (:class:`.medium.ElasticLayer`) the
        tensile crack it is, of normal (nx, ny) and opening volume
        L·H₁·D₀ (:func:`.source.crack_moment_tensor`), whose field has
        azimuthal orders 0 and 2 (:mod:`.plate`).
    hydrophone_xyz_m : sequence of 3 floats, or (N, 3) array_like
        Hydrophone position(s), m: floe-plane x, y and depth z below the top
        of the ice (in the water). Three numbers give a one-channel record
        (``p_pa`` of shape (samples,)); an (N, 3) array, one hydrophone a
        row, gives N channels (``p_pa`` of shape (N, samples)).
    fs_hz : float
        Sampling rate, Hz.
    duration_s : float or None
        Record length, s, from t = 0. None: long enough for the last jump's
        window. A jump at or after the end is an error; windows that run past
        the end are cut, and ``meta["cut_windows"]`` counts them (over all
        channels).
    model : {"exact", "asymptotic", "two-layer"}
        Field model, see :mod:`.green`; elastic ice takes "exact" only.
    source : CrackSource
        Crack speed and Haskell roughening.
    source_depth_m : float or None
        Depth of the equivalent point source, m; None: a jump cuts through the
        whole plate, so in fluid ice a monopole at mid-thickness (the
        paper's), in elastic ice the crack's moment spread evenly over the
        thickness.
    window_s : float
        Length of each jump's window, s (rounded up to a power of two
        samples); it must hold the jump's whole reverberation (the default
        to 1e-3 of the record's peak, against twice as long). Elastic ice:
        at most 0.41 s.
    antialias : bool
        Apply :func:`antialias_response` (an 8th-order causal low-pass at
        0.4 fs).
    progress : bool
        Show a progress bar on runs longer than two seconds.
    fields : dict or None
        Where to keep the fields of unit sources (the wavenumber integral of
        the hydrophones' depths, with its range grid) for later calls:
        records of many runs in one stack at the same depths share them,
        since the field depends on neither the jumps nor the source. An empty
        dict to start; ``meta["fields_reused"]`` counts the depths whose
        field was taken from it.
    max_range_m : float or None
        With ``fields``: make each new field for ranges up to this (m), so
        that later calls with farther jumps can reuse it.

    Returns
    -------
    Record
    """
    clock = time.perf_counter()
    table = (read_breaks(events) if isinstance(events, (str, os.PathLike))
             else validate_breaks(events))
    for name, value in (("fs_hz", fs_hz), ("window_s", window_s)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive, got {value!r}")
    hydrophones, one_channel = hydrophone_array(hydrophone_xyz_m)
    check_in_water(hydrophones, medium, one_channel)
    if medium.elastic and model != "exact":
        raise ValueError(f"model {model!r} is the paper's fluid ice's; elastic ice takes "
                         "model='exact'")
    spread = medium.elastic and source_depth_m is None
    h = medium.ice.thickness_m / 2.0 if source_depth_m is None else float(source_depth_m)
    medium.check_source_depth(h)
    dt = 1.0 / fs_hz
    n_window = 1 << math.ceil(math.log2(window_s * fs_hz))
    if medium.elastic and n_window * dt > _ELASTIC_WINDOW_S:
        raise ValueError(f"window_s = {window_s} s makes windows of {n_window * dt:.4g} s; elastic "
                         f"ice takes at most {_ELASTIC_WINDOW_S} s (a longer window damps the "
                         "complex frequencies less, and the plate's complex modes come nearer "
                         "the integration contour: see plate.plate_contour_depth)")
    pairs = _Pairs(table, hydrophones, medium, h, spread, fs_hz)
    n_samples, cut = _record_samples(table["t_s"], pairs.start, n_window, fs_hz, duration_s)
    spectra = _Spectra(n_window, dt)
    setup_s = time.perf_counter() - clock

    clock = time.perf_counter()
    heard = _Field(medium, model, spectra, None if spread else h, hydrophones[:, 2], pairs,
                   fields, max_range_m, fs_hz)
    table_s = time.perf_counter() - clock

    clock = time.perf_counter()
    pressure = _overlap_add(table, medium, source, spectra, pairs, heard, n_samples,
                            antialias, fs_hz, progress)
    synthesis_s = time.perf_counter() - clock

    meta = {
        "model": model,
        "fs_hz": fs_hz,
        "duration_s": n_samples * dt,
        "duration_extended": duration_s is None,
    }
    if one_channel:
        meta["hydrophone_xyz_m"] = hydrophones[0].tolist()
    else:
        meta["hydrophones_xyz_m"] = hydrophones.tolist()
    meta.update({
        "ice": "elastic" if medium.elastic else "fluid",
        "source_model": ("tensile crack, moment spread over the thickness" if spread else
                         f"tensile crack at {h:g} m" if medium.elastic else
                         f"monopole at {h:g} m"),
        "source_depth_m": None if spread else h,
        "window_samples": n_window,
        "window_s": n_window * dt,
        "damping_per_s": spectra.damping,
        "events": table["t_s"].size,
        "cut_windows": cut,
        "field_evaluation": {f"{depth:g} m": heard.evaluation for depth in heard.depths},
        "antialias": "butterworth order 8 at 0.4 fs" if antialias else None,
        "source": {"crack_speed_m_s": source.crack_speed_m_s,
                   "roughening_amplitude": source.roughening_amplitude,
                   "roughening_frequency": source.roughening_frequency},
        "medium": asdict(medium),
        "versions": {"icefrac_acoustics": __version__, "numpy": np.__version__,
                     "scipy": scipy.__version__, "pyfftw": pyfftw.__version__},
        "timings_s": {"setup": setup_s, "transfer_function": table_s,
                      "synthesis": synthesis_s},
        "fields_reused": heard.reused,
    })
    return Record(t_s=np.arange(n_samples) * dt,
                  p_pa=pressure[0] if one_channel else pressure, fs_hz=fs_hz, meta=meta,
                  hydrophones_xyz_m=hydrophones)


class _Pairs:
    """The geometry of every (hydrophone, jump) pair, arrays of shape
    (channels, jumps): the range ``r`` (m), the cosine of the angle between
    the jump's direction and the line to the hydrophone ``cos_angle``, the
    order-2 field's weight cos 2(φ − α) ``twice`` (an empty row for fluid ice's
    monopole), and the sample each pair's window ``start``s at."""

    def __init__(self, table, hydrophones, medium, h, spread, fs_hz):
        dx = hydrophones[:, :1] - table["x_m"]
        dy = hydrophones[:, 1:2] - table["y_m"]
        # A jump straight above a hydrophone: the field is regular at r = 0,
        # but the transforms take r > 0; a millimetre changes nothing audible.
        self.r = np.maximum(np.hypot(dx, dy), 1e-3)
        slant = np.hypot(self.r, hydrophones[:, 2:] - h)
        tx, ty = jump_directions(table)
        self.cos_angle = (tx * dx + ty * dy) / slant
        self.twice = (crack_azimuthal_weight(*crack_normals(table["nx"], table["ny"]), dx, dy)
                      if medium.elastic else
                      np.empty((hydrophones.shape[0], 0, table["t_s"].size)))
        # No sound can arrive before the jump's nearest point is reached at the
        # fastest speed in the stack (the crack reaches down to the ice's bottom).
        lowest = medium.ice_bottom_m if spread else h
        nearest = np.maximum(np.hypot(self.r, hydrophones[:, 2:] - lowest)
                             - 0.5 * table["length_m"], 0.0)
        earliest = table["t_s"] + nearest / medium.max_speed_m_s
        self.start = np.floor(earliest * fs_hz).astype(np.int64) - _LEAD_SAMPLES


def _record_samples(t_s, start, n_window, fs_hz, duration_s):
    """The record's length in samples, and how many pairs' windows it cuts
    (warned of); ``duration_s`` None: long enough for the last window."""
    if duration_s is None:
        n_samples = max(int(start.max()) + n_window if t_s.size else n_window, 1)
    else:
        if not (np.isfinite(duration_s) and duration_s > 0):
            raise ValueError(f"duration_s must be positive, got {duration_s!r}")
        n_samples = int(round(duration_s * fs_hz))
        late = np.flatnonzero(t_s >= n_samples / fs_hz)
        if late.size:
            raise ValueError(f"duration_s = {duration_s} s ends before {late.size} of the "
                             f"{t_s.size} crack jumps (the first at t = {t_s[late[0]]} s); "
                             "lengthen the record or pass duration_s=None")
    cut = int(np.count_nonzero(start + n_window > n_samples))
    if cut:
        warnings.warn(f"{cut} jump window(s) run past the record's end at "
                      f"{n_samples / fs_hz:.6g} s and are cut there", stacklevel=3)
    return n_samples, cut


class _Spectra:
    """The windows' frequencies. Complex frequencies ω + iσ give the spectrum
    of the window times e^{−σt}: what rings on past the window's end comes
    back, wrapped onto its start, weakened by e^{−σ T_w}; multiplying the
    window by ``undamp`` = e^{σt} undoes the rest."""

    def __init__(self, n_window, dt):
        self.n_window = n_window
        self.damping = math.log(1.0 / _WRAP_SUPPRESSION) / (n_window * dt)
        self.freq = np.fft.rfftfreq(n_window, dt)
        self.omega = 2.0 * np.pi * self.freq + 1j * self.damping
        self.undamp = np.exp(self.damping * np.arange(n_window) * dt)
        self.spacing = 2.0 * np.pi * (self.freq[1] - self.freq[0])
        self.phasor = uniform_phasor(self.freq.size, self.spacing, self.damping)


class _Field:
    """The field of a unit jump at every pair, as :func:`.windows.pair_records`
    reads it: one wavenumber integral for every hydrophone depth (the kernel
    once per frequency), and either its range grid's tables (one Bessel table
    for all depths; a table per depth over the ranges its hydrophones hear),
    or, with fewer ranges than the grid has points, each pair's own field
    summed at its range, or by stationary phase (``model="asymptotic"``).
    ``h``: the point source's depth, m, or None for the elastic crack spread
    over the thickness."""

    def __init__(self, medium, model, spectra, h, hydrophone_depths, pairs, fields,
                 max_range_m, fs_hz):
        self.depths, depth_index = np.unique(hydrophone_depths, return_inverse=True)
        self.members = [np.flatnonzero(depth_index == d) for d in range(self.depths.size)]
        self.pairs, r = pairs, pairs.r
        freq = spectra.freq
        needed = float(r.max()) if r.size else 1.0
        integral, self.reused = _integral(medium, model, freq, h, self.depths, spectra.damping,
                                          needed, max_range_m, fields,
                                          (spectra.n_window, float(fs_hz)))
        self.orders = 1 if integral is None else len(integral.orders)
        self.grid = None
        if integral is None:  # stationary phase: cheap at any range
            self.evaluation = "stationary phase"
            self._own = [np.ascontiguousarray(stationary_phase(medium, spectra.omega,
                                                               r[m].ravel(), h, depth).T)
                         .reshape(m.size, r.shape[1], freq.size)
                         for m, depth in zip(self.members, self.depths)]
        elif fields is not None or integral.range_grid().points < r.size:
            self.grid = integral.range_grid()
            self.evaluation = f"range grid, {self.grid.points} points"
            # Tables kept in ``fields`` serve later calls too: those span every
            # range; a call's own span only the ranges its hydrophones hear.
            frequency = np.arange(freq.size)
            self._layouts = []
            for m, depth in zip(self.members, self.depths):
                span = None if fields is not None else (float(r[m].min()), float(r[m].max()))
                groups = self.grid.tables(depth, span)
                # its tables (one per stride) end to end, their columns per
                # order, their frequencies, and each's stride and first column
                self._layouts.append((self.grid.packed(depth, span),
                                      np.array([rows.shape[0] // self.orders
                                                for _, _, rows, _ in groups]),
                                      end_to_end([frequency[f] for _, f, _, _ in groups]),
                                      [(stride, first) for stride, _, _, first in groups]))
        else:
            self.evaluation = "direct"
            self._own = []
            for m, depth in zip(self.members, self.depths):
                own = integral.direct(depth, r[m].ravel())  # (orders, frequencies, pairs)
                own = own[0] + own[1] * pairs.twice[m].ravel() if self.orders > 1 else own[0]
                self._own.append(np.ascontiguousarray(own.T).reshape(m.size, r.shape[1],
                                                                     freq.size))

    def interpolation(self, d, pair, batch):
        """:func:`.windows.pair_records`' tables, columns, frequencies,
        stencils' first rows, stencils and order weights, and the order to
        take the pairs in, for the ``pair``s (channels, jumps) at depth ``d``,
        hydrophone by hydrophone, of the jumps of ``batch``."""
        n = pair[0].size
        if self.grid is None:  # each pair's own field, a row of one table
            rows = self._own[d][:, batch].reshape(n, -1)
            weights = np.ones((n, 1))
            return (end_to_end([rows]), np.array([n]), end_to_end([np.arange(rows.shape[1])]),
                    np.arange(n)[None], weights[None], weights), np.arange(n)
        weights = np.ones((n, self.orders))  # m = 0, and m = 2
        if self.orders > 1:
            weights[:, 1] = self.pairs.twice[pair]
        tables, columns, frequencies, strides = self._layouts[d]
        r = self.pairs.r[pair]
        at = [lagrange_weights(r / (stride * self.grid.spacing_m)) for stride, _ in strides]
        firsts = np.array([first_row - first for (first_row, _), (_, first) in zip(at, strides)])
        stencils = np.array([stencil for _, stencil in at])
        return ((tables, columns, frequencies, firsts, stencils, weights),
                np.argsort(r, kind="stable"))


def _overlap_add(table, medium, source, spectra, pairs, heard, n_samples, antialias, fs_hz,
                 progress):
    """The record (channels, samples): every pair's window, its field times
    the moving crack's directivity and delay times the jump's emission,
    added in at its start; ``_BATCH`` jumps at a time, each depth's pairs in
    one :func:`.windows.pair_records` call."""
    n_events, n_channels = table["t_s"].size, pairs.r.shape[0]
    pressure = np.zeros((n_channels, n_samples))
    transform = WindowTransform(spectra.n_window)
    emission = np.empty((min(_BATCH, n_events), spectra.freq.size), dtype=complex)
    # numpy's and FFTW's transforms use exp(−iωt) forward, the conjugate of
    # this package's convention; 1/dt turns the spectrum into samples,
    # 1/n_window is the normalisation FFTW's inverse leaves out.
    dt = 1.0 / fs_hz
    filter_response = (antialias_response(spectra.omega, fs_hz) if antialias
                       else np.ones(spectra.freq.size))
    scale = filter_response / (dt * spectra.n_window)
    bar = Progress(n_events * n_channels, "synthesis", enabled=progress)
    for first_jump in range(0, n_events, _BATCH):
        batch = slice(first_jump, min(first_jump + _BATCH, n_events))
        count = batch.stop - batch.start
        emitted = emission[:count]
        for row in range(0, count, _EMISSION_ROWS):
            stop = min(row + _EMISSION_ROWS, count)
            rows = slice(batch.start + row, batch.start + stop)
            emitted[row:stop] = jump_rate_spectrum(
                spectra.omega, table["length_m"][rows, None], table["opening_m"][rows, None],
                medium, source, spectra.phasor)
        emitted *= scale
        for d, members in enumerate(heard.members):
            # the depth's pairs, hydrophone by hydrophone: (channel, jump)
            channel = np.repeat(members, count)
            jump = np.tile(np.arange(count), members.size)
            pair = (channel, batch.start + jump)
            shift, tau = directivity_times(table["length_m"][batch][jump],
                                           pairs.cos_angle[pair], medium, source,
                                           table["t_s"][batch][jump] - pairs.start[pair] * dt)
            field, order = heard.interpolation(d, pair, batch)
            pair_records(*field, shift, tau, jump, emitted, spectra.omega[0], spectra.spacing,
                         order, channel, pairs.start[pair], spectra.undamp, transform.plan,
                         transform.spectrum, transform.window, pressure)
            bar.advance(channel.size)
    bar.close()
    return pressure


def _integral(medium, model, freq, h, depths, damping, needed, max_range_m, fields, window):
    """The wavenumber integral of the jumps' source at every hydrophone depth
    (None for stationary phase), taken from ``fields`` when one there reaches
    ``needed`` m; and how many depths' kernels were reused. ``h`` None: the
    elastic crack spread over the thickness."""
    if model == "asymptotic":
        return None, 0
    key = (medium, model, h, tuple(float(d) for d in depths)) + window
    kept = None if fields is None else fields.get(key)
    if kept is not None and kept[0] >= needed:
        return kept[1], depths.size
    reach = max(needed, max_range_m or 0.0)
    kernel = (ElasticIceSource(medium, "crack", h) if medium.elastic
              else FluidIceMonopole(medium, h, two_layer=model == "two-layer"))
    integral = WavenumberIntegral(kernel, 2.0 * np.pi * freq + 1j * damping, depths, reach)
    if fields is not None:
        fields[key] = (reach, integral)
    return integral, 0
