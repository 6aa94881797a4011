"""Tables of J_m(k r) for complex wavenumbers k on an integration contour and real ranges r.

For |z| ≥ ``LARGE`` Hankel's asymptotic expansion (Abramowitz & Stegun 9.2.5,
9.2.9, 9.2.10),

    J_m(z) = √(2/(πz)) (P_m(z) cos χ_m − Q_m(z) sin χ_m),   χ_m = z − mπ/2 − π/4,
    P_m ~ Σ_j (−1)^j a_{2j}(m) z^{−2j},   Q_m ~ Σ_j (−1)^j a_{2j+1}(m) z^{−2j−1},
    a_k(m) = Π_{l=1..k} (4m² − (2l − 1)²) / (k! 8^k),

truncated after a_15: the terms fall until k ≈ 2|z|, and the first one left
out is below 1e-15 at |z| = 25 for m ≤ 2. χ_m differs from χ₀ by a multiple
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
"""
import math

import numba
import numpy as np

LARGE = 25.0
_TERMS = 16  # a_0 … a_15
_SERIES = 2.0
_SERIES_TERMS = 16  # (|z|²/4)^j/(j!)² < 1e-25 at j = 16, |z| = 2
_MILLER_START = 30


def hankel_coefficients(order, terms=_TERMS):
    """a_k(m), k < ``terms`` (see the module docstring)."""
    a = np.ones(terms)
    for k in range(1, terms):
        a[k] = a[k - 1] * (4.0 * order * order - (2 * k - 1) ** 2) / (8.0 * k)
    return a


@numba.njit(cache=True)
def _series(z, order):
    """J_m(z) = (z/2)^m Σ_j (−z²/4)^j / (j! (j + m)!), for |z| < ``_SERIES``."""
    x = -0.25 * z * z
    term = 1.0 + 0.0j
    for j in range(1, order + 1):
        term *= 0.5 * z / j
    total = term
    for j in range(1, _SERIES_TERMS):
        term *= x / (j * (j + order))
        total += term
    return total


@numba.njit(cache=True)
def _miller(z, orders, low, out, i, j):
    """J_m(z) for each order into out[:, i, j] by the backward recurrence
    f_{n−1} = (2n/z) f_n − f_{n+1} from n = |z| + ``_MILLER_START``,
    normalised by e^{iz} = J₀ + 2 Σ iⁿ Jₙ (e^{−iz} and (−i)ⁿ above the axis):
    for Im z ≤ 0 the sum is as large as its terms (no cancellation). ``low``
    holds f_0 … f_{max order}."""
    top = int(abs(z)) + _MILLER_START
    keep = low.size - 1
    two_over = 2.0 / z
    below = z.imag <= 0.0
    step = -1j if below else 1j  # iⁿ⁻¹ = iⁿ · (−i)
    phase = 1.0 + 0.0j
    for _ in range(top % 4):
        phase /= step
    f_up, f = 0.0j, 1.0 + 0.0j  # f_{n+1}, f_n at n = top
    total = 0.0j  # Σ_{n ≥ 1} iⁿ f_n
    for n in range(top, 0, -1):
        total += phase * f
        phase *= step
        if n <= keep:
            low[n] = f
        f_up, f = f, (n * two_over) * f - f_up
    low[0] = f
    scale = np.exp(1j * z if below else -1j * z) / (f + 2.0 * total)
    for o in range(orders.size):
        out[o, i, j] = scale * low[orders[o]]


@numba.njit(cache=True, fastmath={"contract", "nsz", "arcp"})
def _table(orders, p_coefficients, q_coefficients, k, r, out):
    """J_m(k_i r_j) into out[:, i, j]: Hankel's expansion at |z| ≥ ``LARGE``
    (the coefficients those of P_m and of Q_m·z in powers of z^{−2}, highest
    first), the backward recurrence down to ``_SERIES``, the power series
    below."""
    scale = math.sqrt(2.0 / math.pi)
    low = np.empty(orders.max() + 1, dtype=np.complex128)
    for i in range(k.size):
        for j in range(r.size):
            z = k[i] * r[j]
            size2 = z.real * z.real + z.imag * z.imag
            if size2 < _SERIES * _SERIES:
                for o in range(orders.size):
                    out[o, i, j] = _series(z, orders[o])
                continue
            if size2 < LARGE * LARGE:
                _miller(z, orders, low, out, i, j)
                continue
            w = 1.0 / z
            w2 = w * w
            root = scale * np.sqrt(w)
            x = z.real - 0.25 * math.pi
            grow = math.exp(z.imag)
            cosh, sinh = 0.5 * (grow + 1.0 / grow), 0.5 * (grow - 1.0 / grow)
            c, s = math.cos(x), math.sin(x)
            cos0 = complex(c * cosh, -s * sinh)
            sin0 = complex(s * cosh, c * sinh)
            for o in range(orders.size):
                p = p_coefficients[o, 0] + 0.0j
                q = q_coefficients[o, 0] + 0.0j
                for t in range(1, p_coefficients.shape[1]):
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
                out[o, i, j] = root * (p * cos_m - q * sin_m)


def bessel_table(orders, k, r):
    """J_m(k_i r_j) for each order m: complex array (orders, k.size, r.size).

    Parameters
    ----------
    orders : sequence of int
        Non-negative integer orders.
    k : 1-D array
        Wavenumbers, rad/m, Re k ≥ 0 (a contour in the right half-plane).
    r : 1-D array
        Ranges, m, ≥ 0.
    """
    orders = np.asarray(orders, dtype=np.int64)
    k = np.ascontiguousarray(k, dtype=complex)
    r = np.ascontiguousarray(r, dtype=float)
    a = np.array([hankel_coefficients(m) for m in orders]).reshape(orders.size, _TERMS)
    signs = (-1.0) ** np.arange(_TERMS // 2)
    # Horner's form wants the highest power first
    p = (a[:, 0::2] * signs)[:, ::-1].copy()
    q = (a[:, 1::2] * signs)[:, ::-1].copy()
    out = np.empty((orders.size, k.size, r.size), dtype=complex)
    _table(orders, p, q, k, r, out)
    return out
