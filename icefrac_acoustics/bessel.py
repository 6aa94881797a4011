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
cosh(Im z), as J_m does. Below |z| = ``LARGE``, scipy.special.jv (AMOS),
which costs about five times as much per value and order.
"""
import math

import numba
import numpy as np
from scipy import special

LARGE = 25.0
_TERMS = 16  # a_0 … a_15


def hankel_coefficients(order, terms=_TERMS):
    """a_k(m), k < ``terms`` (see the module docstring)."""
    a = np.ones(terms)
    for k in range(1, terms):
        a[k] = a[k - 1] * (4.0 * order * order - (2 * k - 1) ** 2) / (8.0 * k)
    return a


@numba.njit(cache=True, fastmath={"contract", "nsz", "arcp"})
def _asymptotic(orders, p_coefficients, q_coefficients, k, r, large, out, small):
    """J_m(k_i r_j) by Hankel's expansion into out[:, i, j] where |k_i r_j| ≥
    ``large``; elsewhere ``small[i, j]`` = True. The coefficients are those
    of P_m and of Q_m·z in powers of z^{−2}, highest first."""
    scale = math.sqrt(2.0 / math.pi)
    for i in range(k.size):
        for j in range(r.size):
            z = k[i] * r[j]
            if z.real * z.real + z.imag * z.imag < large * large:
                small[i, j] = True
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
    small = np.zeros((k.size, r.size), dtype=bool)
    _asymptotic(orders, p, q, k, r, LARGE, out, small)
    rows, cols = np.nonzero(small)
    if rows.size:
        z = k[rows] * r[cols]
        for o, m in enumerate(orders):
            out[o, rows, cols] = special.jv(m, z)
    return out
