"""The inner loop of the synthesis, compiled: each jump's window at each hydrophone.

Per (jump, hydrophone) pair the record needs the field at the pair's range
(an interpolation in a range table, :class:`.wavenumber.RangeGrid`), the
moving crack's directivity and delay (:func:`.source.moving_crack_factor`),
and the jump's own emission (:func:`.source.jump_rate_spectrum`), multiplied
at every frequency; then the window's inverse FFT and its addition into the
record. As numpy passes over (pairs × frequencies) arrays these are a dozen
trips through memory, and as batches of spectra, then of FFTs, then of
windows, three trips through the last-level cache; here they are one loop
(:func:`pair_records`), after one matrix product per group of pairs near in
range (each table row read once for the group), that takes each pair's
spectrum through FFTW's inverse transform, called from the compiled code on
buffers that stay in cache (:mod:`.fftw`), and into the record. The phasors e^{iωs} run as
products along the uniform frequency grid, as
:func:`.source.uniform_phasor`'s do, to a relative error of about m·2⁻⁵³ at
the m-th frequency.
"""

import numba
import numpy as np

from .fftw import fftw_execute


# Reassociation and fused multiply-adds let the compiler vectorise the sums;
# no assumption is made about infinities or NaNs.
_FAST = {"reassoc", "contract", "nsz", "arcp"}


@numba.njit(cache=True, fastmath=_FAST)
def _crack_factor(out, omega_first, spacing_rad_s, s, tau):
    """D = (e^{iωs} − e^{iω(s+τ)})/τ, or −iω e^{iωs} at τ = 0, into ``out`` at
    ω = ``omega_first`` + fΔω: each phasor as four interleaved products
    (e^{iΔωs} to the fourth a step), chains that do not wait on each other."""
    n = out.size
    step = np.exp(1j * spacing_rad_s * s)
    step4 = step * step * step * step
    a0 = np.exp(1j * omega_first * s)
    if tau != 0.0:
        a0 /= tau
    a1 = a0 * step
    a2 = a1 * step
    a3 = a2 * step
    if tau == 0.0:
        f = 0
        while f + 3 < n:
            omega = omega_first + f * spacing_rad_s
            out[f] = -1j * omega * a0
            out[f + 1] = -1j * (omega + spacing_rad_s) * a1
            out[f + 2] = -1j * (omega + 2.0 * spacing_rad_s) * a2
            out[f + 3] = -1j * (omega + 3.0 * spacing_rad_s) * a3
            a0 *= step4
            a1 *= step4
            a2 *= step4
            a3 *= step4
            f += 4
        while f < n:
            out[f] = -1j * (omega_first + f * spacing_rad_s) * a0
            a0 *= step
            f += 1
        return
    lag_step = np.exp(1j * spacing_rad_s * (s + tau))
    lag_step4 = lag_step * lag_step * lag_step * lag_step
    b0 = np.exp(1j * omega_first * (s + tau)) / tau
    b1 = b0 * lag_step
    b2 = b1 * lag_step
    b3 = b2 * lag_step
    f = 0
    while f + 3 < n:
        out[f] = a0 - b0
        out[f + 1] = a1 - b1
        out[f + 2] = a2 - b2
        out[f + 3] = a3 - b3
        a0 *= step4
        a1 *= step4
        a2 *= step4
        a3 *= step4
        b0 *= lag_step4
        b1 *= lag_step4
        b2 *= lag_step4
        b3 *= lag_step4
        f += 4
    while f < n:
        out[f] = a0 - b0
        a0 *= step
        b0 *= lag_step
        f += 1


def end_to_end(arrays):
    """Arrays laid end to end, flattened: (values, starts), array s in
    values[starts[s]:starts[s + 1]], a complex one as its real and imaginary
    parts interleaved. :func:`pair_records` takes its groups' tables and
    frequencies so, not as numba's typed lists, which compile anew in every
    process (a second of each floe run's acoustics). One array is not copied."""
    flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
    flat = [a.view(np.float64) if np.iscomplexobj(a) else a for a in flat]
    starts = np.concatenate([[0], np.cumsum([a.size for a in flat])]).astype(np.int64)
    return (flat[0] if len(flat) == 1 else np.concatenate(flat)), starts


# Pairs interpolated together (one matrix product over the table rows their
# stencils share), and how many rows beyond one stencil such a group may span.
_GROUP_PAIRS = 16
_GROUP_SLACK = 8
@numba.njit(cache=True)
def _stencil_rows(first, n_stencil, pair):
    """The rows lo..hi a pair's stencil reads (rows below r = 0 are their
    mirror images)."""
    a = first[pair]
    b = a + n_stencil - 1
    return (a if a >= 0 else (-b if b <= 0 else 0)), max(abs(a), abs(b))


@numba.njit(cache=True, fastmath=_FAST)
def pair_records(tables, columns, freq_index, firsts, stencils, order_weights, start_s,
                 delay_s, jump, emitted, omega_first, spacing_rad_s, order, channel, start,
                 undamp, transform_plan, spectrum, window, pressure):
    """Add each (jump, hydrophone) pair's window into its channel of ``pressure``.

    Per pair p, at each frequency: the field G = Σ_o w_po Σ_q l_pq
    T[o·columns + |first_p + q|], interpolated in the range table T of the
    frequency's group s (``tables``, :func:`end_to_end` of the groups'
    C-contiguous complex tables of shape (orders · columns[s], frequencies
    ``freq_index`` s), ``freq_index`` the groups' frequencies end to end;
    each pair's first rows ``firsts`` (groups, pairs) and stencils l
    ``stencils`` (groups, pairs, stencil); ``order_weights`` w of shape
    (pairs, orders));
    the moving crack's D = (e^{iωs} − e^{iω(s+τ)})/τ (−iω e^{iωs} at τ = 0),
    s = ``start_s``, τ = ``delay_s``, ω = ``omega_first`` + fΔω; the
    emission E = ``emitted`` row ``jump_p``. conj(G·D·E) (the exp(+iωt)
    spectrum FFTW's inverse expects) goes into ``spectrum``, ``transform_plan``
    turns it into ``window`` (:class:`WindowTransform`), and the window, times
    ``undamp`` (e^{σt}: the complex frequency's damping undone), is added
    into ``pressure[channel_p]`` from sample ``start_p`` on; what falls outside
    the record is dropped.

    Pairs are visited in ``order`` (by range): up to ``_GROUP_PAIRS``
    consecutive ones whose stencils lie within ``_GROUP_SLACK`` rows more
    than one stencil in every table are interpolated together, one matrix
    product per table (BLAS, on the real view: the weights are real), so that
    each table row is read once for all of them; then each pair's spectrum,
    transform and addition, with its spectrum and window in cache.
    """
    table_values, table_starts = tables
    freq_values, freq_starts = freq_index
    n_freq = emitted.shape[1]
    n_orders = order_weights.shape[1]
    n_tables = columns.size
    n_stencil = stencils.shape[2]
    n_pairs = order.size
    n_samples = pressure.shape[1]
    width = window.size
    weights = np.zeros((n_orders, _GROUP_PAIRS, n_stencil + _GROUP_SLACK))
    fields = [np.empty((_GROUP_PAIRS, 2 * (freq_starts[s + 1] - freq_starts[s])))
              for s in range(n_tables)]
    factor = np.empty(n_freq, dtype=np.complex128)
    lows, highs = np.empty(n_tables, dtype=np.int64), np.empty(n_tables, dtype=np.int64)
    begin = 0
    while begin < n_pairs:
        for s in range(n_tables):
            lows[s], highs[s] = _stencil_rows(firsts[s], n_stencil, order[begin])
        end = begin + 1
        while end < n_pairs and end - begin < _GROUP_PAIRS:
            fits = True
            for s in range(n_tables):
                low, high = _stencil_rows(firsts[s], n_stencil, order[end])
                if max(high, highs[s]) - min(low, lows[s]) + 1 > n_stencil + _GROUP_SLACK:
                    fits = False
                    break
            if not fits:
                break
            for s in range(n_tables):
                low, high = _stencil_rows(firsts[s], n_stencil, order[end])
                lows[s], highs[s] = min(low, lows[s]), max(high, highs[s])
            end += 1
        count = end - begin
        for s in range(n_tables):
            row_width = 2 * (freq_starts[s + 1] - freq_starts[s])
            rows = table_values[table_starts[s]:table_starts[s + 1]].reshape(
                (n_orders * columns[s], row_width))
            first, stencil = firsts[s], stencils[s]
            lo = lows[s]
            span = highs[s] - lo + 1
            weights[:, :count, :span] = 0.0
            for i in range(count):
                p = order[begin + i]
                for q in range(n_stencil):
                    row = abs(first[p] + q) - lo
                    for o in range(n_orders):
                        weights[o, i, row] += order_weights[p, o] * stencil[p, q]
            field = fields[s][:count]
            np.dot(np.ascontiguousarray(weights[0, :count, :span]), rows[lo:lo + span], field)
            for o in range(1, n_orders):
                top = o * columns[s] + lo
                field += np.dot(np.ascontiguousarray(weights[o, :count, :span]),
                                rows[top:top + span])
        for i in range(count):
            p = order[begin + i]
            _crack_factor(factor, omega_first, spacing_rad_s, start_s[p], delay_s[p])
            e = emitted[jump[p]]
            for s in range(n_tables):
                g = fields[s][i]
                index = freq_values[freq_starts[s]:freq_starts[s + 1]]
                for j in range(index.size):
                    f = index[j]
                    spectrum[f] = np.conj((g[2 * j] + 1j * g[2 * j + 1]) * factor[f] * e[f])
            fftw_execute(transform_plan)
            n0 = start[p]
            lo, hi = max(n0, 0), min(n0 + width, n_samples)
            if hi <= lo:
                continue
            # slices first, so that the loop has no bounds of its own to check
            target = pressure[channel[p], lo:hi]
            part, damping = window[lo - n0:hi - n0], undamp[lo - n0:hi - n0]
            for j in range(hi - lo):
                target[j] += part[j] * damping[j]
        begin = end
