"""The inner loops of the synthesis, compiled: each jump's window at each hydrophone.

Per (jump, hydrophone) pair the record needs the field at the pair's range
(an interpolation in a range table, :class:`.wavenumber.RangeGrid`), the
moving crack's directivity and delay (:func:`.source.moving_crack_factor`),
and the jump's own emission (:func:`.source.jump_rate_spectrum`), multiplied
at every frequency; then an inverse FFT (batched, in :mod:`.synthesis`) and
the window's addition into the record. As numpy passes over (pairs ×
frequencies) arrays these are a dozen trips through memory; here they are one
loop per pair that keeps its row in cache. The phasors e^{iωs} run as
products along the uniform frequency grid, as :func:`.source.uniform_phasor`'s
do, to a relative error of about m·2⁻⁵³ at the m-th frequency.
"""
import numba
import numpy as np


# Reassociation and fused multiply-adds let the compiler vectorise the sums;
# no assumption is made about infinities or NaNs.
_FAST = {"reassoc", "contract", "nsz", "arcp"}


@numba.njit(cache=True, fastmath=_FAST)
def pair_spectra(table, columns, first, stencil, order_weights, start_s, delay_s, jump,
                 emitted, omega_first, spacing_rad_s, f0, order, out):
    """Write conj(G · D · E) into ``out[p, f0:f0 + table.shape[1]]`` for each pair p.

    G = Σ_o w_po Σ_q l_pq table[o·columns + |first_p + q|] (the field, an
    interpolation in range; ``table`` C-contiguous; ``stencil`` l of shape (pairs, stencil),
    ``order_weights`` w of shape (pairs, orders)); D = (e^{iω s} − e^{iω(s+τ)})/τ
    (−iω e^{iωs} at τ = 0), s = ``start_s``, τ = ``delay_s``; E = ``emitted``
    row ``jump_p``. ω = ``omega_first`` + (f − f0)Δω. The conjugate is the
    exp(+iωt) spectrum FFTW's inverse transform expects. Pairs are visited in
    ``order`` (by range: neighbours share table rows while they are in cache).
    """
    n_freq = table.shape[1]
    n_stencil = stencil.shape[1]
    n_orders = order_weights.shape[1]
    # The interpolation as matrix-vector products (BLAS) on the real view:
    # the weights are real, and a stencil's rows are contiguous.
    rows = table.view(np.float64)
    field = np.empty(2 * n_freq)
    folded = np.empty(n_stencil)
    for p in order:
        lo = first[p]
        count = n_stencil
        weights = stencil[p]
        if lo < 0:  # rows below r = 0 are their mirror images
            count = max(-lo, lo + n_stencil - 1) + 1
            folded[:count] = 0.0
            for q in range(n_stencil):
                folded[abs(lo + q)] += stencil[p, q]
            lo, weights = 0, folded[:count]
        field[:] = 0.0
        for o in range(n_orders):
            block = rows[o * columns + lo:o * columns + lo + count]
            field += order_weights[p, o] * np.dot(weights, block)
        s, tau = start_s[p], delay_s[p]
        lead = np.exp(1j * omega_first * s)
        lead_step = np.exp(1j * spacing_rad_s * s)
        e = emitted[jump[p]]
        target = out[p]
        if tau == 0.0:
            omega = omega_first
            for f in range(n_freq):
                g = field[2 * f] + 1j * field[2 * f + 1]
                target[f0 + f] = np.conj(g * (-1j * omega * lead) * e[f0 + f])
                lead *= lead_step
                omega += spacing_rad_s
        else:
            lag = np.exp(1j * omega_first * (s + tau))
            lag_step = np.exp(1j * spacing_rad_s * (s + tau))
            inverse = 1.0 / tau
            for f in range(n_freq):
                g = field[2 * f] + 1j * field[2 * f + 1]
                target[f0 + f] = np.conj(g * ((lead - lag) * inverse) * e[f0 + f])
                lead *= lead_step
                lag *= lag_step


@numba.njit(cache=True, fastmath=_FAST)
def overlap_add(pressure, windows, starts, undamp):
    """Add each window, times ``undamp`` (e^{σt}, the complex frequency's
    damping undone), into ``pressure`` from sample ``starts[i]`` on; what
    falls outside the record is dropped."""
    n = pressure.size
    width = windows.shape[1]
    for i in range(starts.size):
        n0 = starts[i]
        lo, hi = max(n0, 0), min(n0 + width, n)
        if hi <= lo:
            continue
        # slices first, so that the loop has no bounds of its own to check
        target = pressure[lo:hi]
        window, factor = windows[i, lo - n0:hi - n0], undamp[lo - n0:hi - n0]
        for j in range(hi - lo):
            target[j] += window[j] * factor[j]
