"""Tables of J_m(k r) for complex wavenumbers k on an integration contour and real ranges r.

For |z| ≥ ``LARGE`` Hankel's asymptotic expansion (Abramowitz & Stegun 9.2.5,
9.2.9, 9.2.10),

    J_m(z) = √(2/(πz)) (P_m(z) cos χ_m − Q_m(z) sin χ_m),   χ_m = z − mπ/2 − π/4,
    P_m ~ Σ_j (−1)^j a_{2j}(m) z^{−2j},   Q_m ~ Σ_j (−1)^j a_{2j+1}(m) z^{−2j−1},
    a_k(m) = Π_{l=1..k} (4m² − (2l − 1)²) / (k! 8^k),

truncated after a_15 at |z| = 25, where the terms fall until k ≈ 2|z| and the
first one left out is below 1e-15 for m ≤ 2; at larger |z| after fewer terms,
the fewest whose first one left out is below 1e-16 (a_7 from |z| ≈ 134 for
m ≤ 2, most of a contour's table). χ_m differs from χ₀ by a multiple
of π/2, so one sine, cosine and exponential serve every order; where the
contour lies below the real axis (Im z < 0) cos χ and sin χ grow like
cosh(Im z), as J_m does. Below |z| = ``LARGE``, Miller's backward
recurrence from n = |z| + 30, every order from one pass, normalised by
e^{iz} = J₀ + 2 Σ iⁿ Jₙ (Abramowitz & Stegun 9.1.41 at θ = 0), a sum
without cancellation below the real axis, where the contour lies; below
|z| = 2 the power series (A&S 9.1.10). Against scipy.special.jv (AMOS) over
the contour of a 32 m reach: 2e-15 of J's envelope √(2/π|z|) cosh(Im z)
below |z| = 25, 8e-14 above (tests/acoustics/test_bessel.py), at a sixth
of its cost for the two orders of a crack (0.11 s against 0.65 s for a
million values of each).

:func:`bessel_tables` fills several tables that share their wavenumbers and
some of their ranges (a range grid's strides) at once, each value computed
once and written where it is needed.
"""
import math

import numba
import numpy as np
from scipy import special

LARGE = 25.0
_TERMS = 16  # a_0 … a_15
_SERIES = 2.0
_SERIES_TERMS = 12  # (|z|²/4)^j/(j!)² < 5e-18 at j = 12, |z| = 2
_MILLER_START = 30
_LEFT_OUT = 1e-16  # Hankel's first term left out, beyond |z| = LARGE


def hankel_coefficients(order, terms=_TERMS):
    """a_k(m), k < ``terms`` (see the module docstring)."""
    a = np.ones(terms)
    for k in range(1, terms):
        a[k] = a[k - 1] * (4.0 * order * order - (2 * k - 1) ** 2) / (8.0 * k)
    return a


def series_coefficients(order, terms=_SERIES_TERMS):
    """(−1/4)^j / (j! (j + m)!), j < ``terms``, highest first (Horner's form in z²)."""
    j = np.arange(terms)
    return ((-0.25) ** j / (special.factorial(j) * special.factorial(j + order)))[::-1].copy()


@numba.njit(cache=True)
def _series(z, order, coefficients):
    """J_m(z) = (z/2)^m Σ_j (−z²/4)^j / (j! (j + m)!), for |z| < ``_SERIES``
    (``coefficients`` those of the sum in powers of z², highest first)."""
    z2 = z * z
    total = coefficients[0] + 0.0j
    for j in range(1, coefficients.size):
        total = total * z2 + coefficients[j]
    half = 0.5 * z
    for _ in range(order):
        total *= half
    return total


@numba.njit(cache=True)
def _miller(z, orders, low, residues, values):
    """J_m(z) for each order into ``values`` by the backward recurrence
    f_{n−1} = (2n/z) f_n − f_{n+1} from n = |z| + ``_MILLER_START``,
    normalised by e^{iz} = J₀ + 2 Σ iⁿ Jₙ (e^{−iz} and (−i)ⁿ above the axis):
    for Im z ≤ 0 the sum is as large as its terms (no cancellation). The
    sum from f_n's four residues n mod 4, each times its power of i once at
    the end. ``low`` holds f_0 … f_{max order}, ``residues`` the four sums."""
    top = int(abs(z)) + _MILLER_START
    keep = low.size - 1
    two_over = 2.0 / z
    residues[:] = 0.0
    f_up, f = 0.0j, 1.0 + 0.0j  # f_{n+1}, f_n at n = top
    for n in range(top, 0, -1):
        residues[n & 3] += f
        if n <= keep:
            low[n] = f
        f_up, f = f, (n * two_over) * f - f_up
    low[0] = f
    below = z.imag <= 0.0
    odd = 1j * (residues[1] - residues[3])  # Σ iⁿ f_n over odd n
    total = residues[0] - residues[2] + (odd if below else -odd)
    scale = np.exp(1j * z if below else -1j * z) / (f + 2.0 * total)
    for o in range(orders.size):
        values[o] = scale * low[orders[o]]


@numba.njit(cache=True, fastmath={"contract", "nsz", "arcp"})
def _hankel(z, w, root, orders, p_coefficients, q_coefficients, first_term, values):
    """J_m(z) for each order into ``values`` by Hankel's expansion, given
    w = 1/z and root = √(2/(πz)); Horner's form from ``first_term`` (the
    coefficients those of P_m and of Q_m·z in powers of z^{−2}, highest first)."""
    w2 = w * w
    x = z.real - 0.25 * math.pi
    grow = math.exp(z.imag)
    cosh, sinh = 0.5 * (grow + 1.0 / grow), 0.5 * (grow - 1.0 / grow)
    c, s = math.cos(x), math.sin(x)
    cos0 = complex(c * cosh, -s * sinh)
    sin0 = complex(s * cosh, c * sinh)
    for o in range(orders.size):
        p = p_coefficients[o, first_term] + 0.0j
        q = q_coefficients[o, first_term] + 0.0j
        for t in range(first_term + 1, p_coefficients.shape[1]):
            p = p * w2 + p_coefficients[o, t]
            q = q * w2 + q_coefficients[o, t]
        q *= w
        turn = orders[o] % 4  # χ_m = χ₀ − mπ/2
        if turn == 0:
            cos_m, sin_m = cos0, sin0
        elif turn == 1:
            cos_m, sin_m = sin0, -cos0
        elif turn == 2:
            cos_m, sin_m = -cos0, -sin0
        else:
            cos_m, sin_m = -sin0, cos0
        values[o] = root * (p * cos_m - q * sin_m)


@numba.njit(cache=True)
def _tables(orders, series, p_coefficients, q_coefficients, enough, k, r, reach, owners, start,
            rows, order_step, row_step, planes, out):
    """J_m(k_i r_j) into the flat real ``out`` at position n = start[e] +
    m·order_step[e] + i·row_step[e] for each owner e of range j,
    owners[j]:owners[j + 1], that has more than i rows (rows[e]); ``reach[j]``:
    the most rows any owner of range j has. ``planes`` = (scale, imaginary,
    summed): the real part goes to out[scale·n], the imaginary part
    ``imaginary`` further on and, for ``summed`` > 0, their sum ``summed``
    further on. Hankel's expansion at |z| ≥ ``LARGE`` from the first term
    that ``enough`` (|z|² from which each first term suffices, increasing)
    allows, the backward recurrence down to ``_SERIES``, the power series
    below."""
    scale, imaginary, summed = planes
    low = np.empty(orders.max() + 1, dtype=np.complex128)
    residues = np.empty(4, dtype=np.complex128)
    values = np.empty(orders.size, dtype=np.complex128)
    # √(2/(πz)) = √(2/π) √(1/k) / √r and 1/z = (1/k)(1/r): the square root
    # and the division once per node and per range (r > 0 is real)
    inverse_k = 1.0 / k
    root_k = math.sqrt(2.0 / math.pi) * np.sqrt(inverse_k)
    inverse_r = np.zeros(r.size)
    root_r = np.zeros(r.size)
    for j in range(r.size):
        if r[j] > 0.0:
            inverse_r[j] = 1.0 / r[j]
            root_r[j] = math.sqrt(inverse_r[j])
    for i in range(k.size):
        for j in range(r.size):
            if i >= reach[j]:
                continue
            z = k[i] * r[j]
            size2 = z.real * z.real + z.imag * z.imag
            if size2 < _SERIES * _SERIES:
                for o in range(orders.size):
                    values[o] = _series(z, orders[o], series[o])
            elif size2 < LARGE * LARGE:
                _miller(z, orders, low, residues, values)
            else:
                first = 0
                while first + 1 < enough.size and size2 >= enough[first + 1]:
                    first += 1
                _hankel(z, inverse_k[i] * inverse_r[j], root_k[i] * root_r[j], orders,
                        p_coefficients, q_coefficients, first, values)
            for e in range(owners[j], owners[j + 1]):
                if i < rows[e]:
                    at = start[e] + i * row_step[e]
                    for o in range(orders.size):
                        n = scale * (at + o * order_step[e])
                        out[n] = values[o].real
                        out[n + imaginary] = values[o].imag
                        if summed > 0:
                            out[n + summed] = values[o].real + values[o].imag


def _horner_coefficients(orders):
    """P_m's and Q_m·z's coefficients in powers of z^{−2}, highest first, and
    the |z|² from which Horner's form may start at each of them: the first
    term left out is below ``_LEFT_OUT`` for every order (at the first, all
    ``_TERMS``: from ``LARGE``)."""
    a = np.array([hankel_coefficients(m, _TERMS + 2) for m in orders])
    signs = (-1.0) ** np.arange(_TERMS // 2)
    p = (a[:, 0:_TERMS:2] * signs)[:, ::-1].copy()
    q = (a[:, 1:_TERMS:2] * signs)[:, ::-1].copy()
    kept = np.arange(_TERMS // 2, 0, -1)  # terms of P (and of Q) from each first one
    left_out = np.abs(a[:, None, :])
    size = np.maximum((left_out[..., 2 * kept] / _LEFT_OUT) ** (1.0 / (2 * kept)),
                      (left_out[..., 2 * kept + 1] / _LEFT_OUT) ** (1.0 / (2 * kept + 1)))
    enough = np.maximum(size.max(axis=(0, 1)), LARGE) ** 2
    enough[0] = LARGE ** 2
    return p, q, np.maximum.accumulate(enough)


def bessel_tables(orders, k, r, parts, gauss=False):
    """J_m(k_i r_j) on parts of one (k, r) table, each value computed once.

    Parameters
    ----------
    orders : sequence of int
        Non-negative integer orders.
    k : 1-D array
        Wavenumbers, rad/m, Re k ≥ 0 (a contour in the right half-plane).
    r : 1-D array
        Ranges, m, ≥ 0.
    parts : sequence of (rows, columns)
        Each part's first ``rows`` wavenumbers and its ranges, indices into
        ``r``.
    gauss : bool
        Return each table as the three real arrays that Gauss's form of a
        complex matrix product takes (see :func:`.wavenumber.gauss_product`).

    Returns
    -------
    list of complex arrays, (orders, rows, len(columns)) for each part: what
    ``bessel_table(orders, k[:rows], r[columns])`` gives; with ``gauss``,
    real arrays (3, orders, rows, len(columns)): the real part, the
    imaginary part and their sum.
    """
    orders = np.asarray(orders, dtype=np.int64)
    k = np.ascontiguousarray(k, dtype=complex)
    r = np.ascontiguousarray(r, dtype=float)
    rows = np.array([n for n, _ in parts], dtype=np.int64)
    if rows.size and rows.max() > k.size:
        raise ValueError(f"a part asks for {rows.max()} wavenumbers of {k.size}")
    columns = [np.asarray(c, dtype=np.int64) for _, c in parts]
    sizes = np.array([orders.size * n * c.size for n, c in zip(rows, columns)], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    # one entry per (part, column): where its values go in the flat buffer
    none = np.empty(0, dtype=np.int64)
    at = np.concatenate(columns + [none])
    owner = np.concatenate([np.full(c.size, p, dtype=np.int64) for p, c in enumerate(columns)]
                           + [none])
    start = np.concatenate([offsets[p] + np.arange(c.size) for p, c in enumerate(columns)]
                           + [none])
    by_range = np.argsort(at, kind="stable")
    owners = np.searchsorted(at[by_range], np.arange(r.size + 1))
    reach = np.zeros(r.size, dtype=np.int64)
    np.maximum.at(reach, at, rows[owner])
    width = np.array([c.size for c in columns], dtype=np.int64)
    total = int(offsets[-1])
    # planar real arrays, one after the other, or a complex array's floats
    out = np.empty(3 * total) if gauss else np.empty(total, dtype=complex)
    planes = (1, total, 2 * total) if gauss else (2, 1, 0)
    p, q, enough = _horner_coefficients(orders)
    owner = owner[by_range]
    series = np.array([series_coefficients(m) for m in orders]).reshape(orders.size, -1)
    _tables(orders, series, p, q, enough, k, r, reach, owners, start[by_range], rows[owner],
            (rows * width)[owner], width[owner], planes, out.view(np.float64))
    if gauss:
        out = out.reshape(3, total)
        return [out[:, offsets[i]:offsets[i + 1]].reshape(3, orders.size, n, c.size)
                for i, (n, c) in enumerate(zip(rows, columns))]
    return [out[offsets[i]:offsets[i + 1]].reshape(orders.size, n, c.size)
            for i, (n, c) in enumerate(zip(rows, columns))]


def bessel_table(orders, k, r):
    """J_m(k_i r_j) for each order m: complex array (orders, k.size, r.size),
    the orders, wavenumbers (rad/m) and ranges (m) as :func:`bessel_tables`
    takes them."""
    r = np.atleast_1d(r)
    return bessel_tables(orders, k, r, [(np.size(k), np.arange(r.size))])[0]
