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
import math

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
    frequency's group (``tables[s]``, C-contiguous, (orders · columns[s],
    frequencies ``freq_index[s]``); ``firsts[s]``, ``stencils[s]`` of shape
    (pairs,), (pairs, stencil); ``order_weights`` w of shape (pairs, orders));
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
    n_freq = emitted.shape[1]
    n_orders = order_weights.shape[1]
    n_tables = len(tables)
    n_pairs = order.size
    n_samples = pressure.shape[1]
    width = window.size
    span_max = 0
    for s in range(n_tables):
        span_max = max(span_max, stencils[s].shape[1] + _GROUP_SLACK)
    weights = np.zeros((n_orders, _GROUP_PAIRS, span_max))
    fields = [np.empty((_GROUP_PAIRS, 2 * freq_index[s].size)) for s in range(n_tables)]
    factor = np.empty(n_freq, dtype=np.complex128)
    lows, highs = np.empty(n_tables, dtype=np.int64), np.empty(n_tables, dtype=np.int64)
    begin = 0
    while begin < n_pairs:
        for s in range(n_tables):
            lows[s], highs[s] = _stencil_rows(firsts[s], stencils[s].shape[1], order[begin])
        end = begin + 1
        while end < n_pairs and end - begin < _GROUP_PAIRS:
            fits = True
            for s in range(n_tables):
                low, high = _stencil_rows(firsts[s], stencils[s].shape[1], order[end])
                if (max(high, highs[s]) - min(low, lows[s]) + 1
                        > stencils[s].shape[1] + _GROUP_SLACK):
                    fits = False
                    break
            if not fits:
                break
            for s in range(n_tables):
                low, high = _stencil_rows(firsts[s], stencils[s].shape[1], order[end])
                lows[s], highs[s] = min(low, lows[s]), max(high, highs[s])
            end += 1
        count = end - begin
        for s in range(n_tables):
            rows = tables[s].view(np.float64)
            first, stencil = firsts[s], stencils[s]
            n_stencil = stencil.shape[1]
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
                index = freq_index[s]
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


@numba.njit(cache=True)
def _up(x):
    """√x on the branch Im ≥ 0: t = √((|x| + |Re x|)/2) and |Im x|/(2t), the
    root without hypot's cost or a difference of near-equal terms."""
    re, im = x.real, x.imag
    t = math.sqrt(0.5 * (math.sqrt(re * re + im * im) + abs(re)))
    if t == 0.0:
        return 0.0j
    other = 0.5 * abs(im) / t
    if re >= 0.0:
        return complex(-t if im < 0.0 else t, other)
    return complex(-other if im < 0.0 else other, t)


@numba.njit(cache=True)
def _mean_exp(x):
    """(e^x − 1)/x for complex x, the difference taken without losing digits:
    e^x − 1 = (e^{Re x} − 1) cos y − 2 sin²(y/2) + i e^{Re x} sin y, y = Im x."""
    if x == 0:
        return 1.0 + 0.0j
    grow, y = math.expm1(x.real), x.imag
    half = math.sin(0.5 * y)
    return complex(grow * math.cos(y) - 2.0 * half * half, (grow + 1.0) * math.sin(y)) / x


@numba.njit(cache=True)
def _mean_of(e, x):
    """(e − 1)/x for e = e^x, Re x ≤ 0: the exponential already at hand,
    where |x| ≥ 0.1 and e − 1 keeps its digits (error ≤ 10 ε), else
    :func:`_mean_exp`."""
    if x.real * x.real + x.imag * x.imag < 0.01:
        return _mean_exp(x)
    return (e - 1.0) / x


@numba.njit(cache=True)
def _norm2(z):
    return z.real * z.real + z.imag * z.imag


@numba.njit(cache=True)
def plate_coefficients(omega, k, g2, bottom, alpha, beta, lam, mu, rho, rho2, thickness,
                       source_depth, jumps, scales, out):
    """:class:`.plate.ElasticIceSource`'s C_m by the plate's reflection form,
    compiled: the same formulas as :class:`.plate._Plate` (``transmitted``,
    ``emitted``, the Rayleigh function and the source's paths) at every
    (frequency, wavenumber) of a block. ``omega`` (freqs,), ``k`` (nodes,),
    ``g2``, ``bottom`` (freqs, nodes); ``jumps`` (orders, 2): [u_z] and
    [σ_kz]/(ik) per unit volume; ``scales`` (orders,); ``source_depth`` < 0
    for the source spread over the thickness; ``out`` (orders, freqs, nodes).
    Each denominator is inverted once (a complex division costs three
    products)."""
    ratio = (beta / alpha) ** 2
    for i in range(omega.size):
        w = omega[i]
        rw2 = rho * w * w
        ka2, kb2 = (w / alpha) ** 2, (w / beta) ** 2
        m2_factor = rho2 * w * w
        # the Rayleigh numerator's powers of ρω², by products (a complex
        # power is a logarithm and an exponential)
        rw4, rw6 = rw2 * rw2, rw2 * rw2 * rw2
        c3, c2, c1, c0 = (16.0 * rw2 * (ratio - 1.0), 8.0 * rw4 * (3.0 - 2.0 * ratio),
                          -8.0 * rw6, rw6 * rw2)
        for j in range(k.size):
            kk = k[j]
            k2 = kk * kk
            ga, gb = _up(ka2 - k2), _up(kb2 - k2)
            a = 2.0 * mu * k2 - rw2
            b = 2.0 * mu * kk * gb
            c = 2.0 * mu * kk * ga
            direct = a * a + b * c
            anti = a * a - b * c
            if _norm2(direct) < _norm2(anti):
                ms = mu * k2
                rayleigh = (((c3 * ms + c2) * ms + c1) * ms + c0) / anti
            else:
                rayleigh = direct
            per_rayleigh = 1.0 / rayleigh
            f11 = -anti * per_rayleigh
            f12 = -2.0 * a * b * per_rayleigh
            f21 = 2.0 * a * c * per_rayleigh
            bw = bottom[i, j]
            m1 = -1j * g2[i, j] * (1.0 - bw)
            m2 = m2_factor * (1.0 + bw)
            cross = 1j * m2 * ga * rw2
            per_delta = 1.0 / (cross - m1 * rayleigh)
            b11 = (m1 * anti + cross) * per_delta
            b12 = -2.0 * a * b * m1 * per_delta
            b21 = 2.0 * a * c * m1 * per_delta
            b22 = (m1 * anti - cross) * per_delta
            transmit = 2j * ga * rw2 * per_delta
            t1, t2 = -a * transmit, b * transmit
            xa, xb = 1j * ga * thickness, 1j * gb * thickness
            ea, eb = np.exp(xa), np.exp(xb)
            q11, q12, q21, q22 = ea * f11 * ea, ea * f12 * eb, eb * f21 * ea, eb * f11 * eb
            n11 = 1.0 - (q11 * b11 + q12 * b21)
            n12 = -(q11 * b12 + q12 * b22)
            n21 = -(q21 * b11 + q22 * b21)
            n22 = 1.0 - (q21 * b12 + q22 * b22)
            per_det = 1.0 / (n11 * n22 - n12 * n21)
            if source_depth < 0:
                top_a = bottom_a = _mean_of(ea, xa)
                top_b = bottom_b = _mean_of(eb, xb)
            else:
                top_a = np.exp(1j * ga * source_depth)
                bottom_a = np.exp(1j * ga * (thickness - source_depth))
                top_b = np.exp(1j * gb * source_depth)
                bottom_b = np.exp(1j * gb * (thickness - source_depth))
            per_p = 0.5j / (ga * rw2)
            per_s = 0.5 / rw2
            for m in range(jumps.shape[0]):
                ju, jt = jumps[m, 0], 1j * kk * jumps[m, 1]
                p = (a * ju + 1j * kk * jt) * per_p
                s = (jt - 2j * mu * kk * ju) * per_s
                u1, u2 = p * top_a, -s * top_b
                r1 = ea * (f11 * u1 + f12 * u2) + p * bottom_a
                r2 = eb * (f21 * u1 + f11 * u2) + s * bottom_b
                w1 = (n22 * r1 - n12 * r2) * per_det
                w2 = (n11 * r2 - n21 * r1) * per_det
                out[m, i, j] = scales[m] * (t1 * w1 + t2 * w2)

