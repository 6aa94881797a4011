"""The elastic plate's C_m at every (frequency, wavenumber) of a block, compiled.

The formulas are :class:`.plate._Plate`'s reflection form (``transmitted``,
``emitted``, the Rayleigh function and the source's paths; see :mod:`.plate`),
arranged for the many nodes of a wavenumber integral:

- The source's waves (p, s) enter the water's amplitude linearly,
  T = t·(I − ΛR_fΛR_b)⁻¹(ΛR_f s↑ + s↓) = p A + s B, so A and B are made once
  per node and each azimuthal order costs two products: with v the row
  t·N⁻¹ (N = I − ΛR_fΛR_b, t = (t₁, t₂)),

      A = v₁(e_α f₁₁ τ_α + β_α) + v₂ e_β f₂₁ τ_α,
      B = v₂(β_β − e_β f₁₁ τ_β) − v₁ e_α f₁₂ τ_β,

  e = e^{iγH}, τ, β a wave's path factors to the top and to the bottom
  (:func:`source_paths`), and for jumps [u_z] = j_u, [σ_kz] = ik j_τ,
  p = (a j_u − k² j_τ)/(2γ_α ρω²)·i and s = ik(j_τ − 2μ j_u)/(2ρω²).
- Every denominator is one real division: 1/z = z̄/|z|² (the plate's
  quantities stay within 1e±60 of one, far from overflow).
- The exponentials are numpy's, on real arrays (e^{iγd} = e^{−d Im γ}(cos + i
  sin)(d Re γ)): vectorised, a few nanoseconds a node where the compiled
  complex exponential takes tens.

Measured on the synthesis benchmark's blocks (2,049 frequencies, 860,000
nodes): 86 to 90 ns a node against 121 ns for the form node by node, the
same to 3.5e-13 of each block's largest coefficient.
"""
import math

import numba
import numpy as np

# Fused multiply-adds and reciprocals; no assumption about infinities or NaNs.
_FAST = {"contract", "nsz", "arcp"}


@numba.njit(cache=True, fastmath=_FAST)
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


@numba.njit(cache=True, fastmath=_FAST)
def _inverse(z):
    scale = 1.0 / (z.real * z.real + z.imag * z.imag)
    return complex(z.real * scale, -z.imag * scale)


@numba.njit(cache=True, fastmath=_FAST)
def _norm2(z):
    return z.real * z.real + z.imag * z.imag


@numba.njit(cache=True)
def vertical_wavenumbers(omega, k, alpha, beta, ga, gb):
    """γ_α, γ_β = √((ω/c)² − k²) (Im ≥ 0) into ``ga``, ``gb`` (freqs, nodes)."""
    for i in range(omega.size):
        ka2, kb2 = (omega[i] / alpha) ** 2, (omega[i] / beta) ** 2
        for j in range(k.size):
            k2 = k[j] * k[j]
            ga[i, j] = _up(ka2 - k2)
            gb[i, j] = _up(kb2 - k2)


def exp_i(gamma, distance_m):
    """e^{iγd} from numpy's real exponential, cosine and sine."""
    decay = np.exp(-distance_m * gamma.imag)
    phase = distance_m * gamma.real
    out = np.empty(gamma.shape, dtype=complex)
    out.real = decay * np.cos(phase)
    out.imag = decay * np.sin(phase)
    return out


def mean_exp_i(gamma, thickness_m):
    """(e^{iγH} − 1)/(iγH), the mean of e^{iγh} over 0 < h < H, with
    e^{x} − 1 = (e^{Re x} − 1) cos y − 2 sin²(y/2) + i e^{Re x} sin y (y = Im x):
    no digits lost where |γH| is small."""
    x = 1j * thickness_m * gamma
    grow = np.expm1(x.real)
    half = np.sin(0.5 * x.imag)
    minus_one = np.empty(gamma.shape, dtype=complex)
    minus_one.real = grow * np.cos(x.imag) - 2.0 * half * half
    minus_one.imag = (grow + 1.0) * np.sin(x.imag)
    still = x == 0
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = minus_one / np.where(still, 1.0, x)
    mean[still] = 1.0
    return mean


def source_paths(ga, gb, thickness_m, source_depth_m):
    """The (P, S) waves' path factors from the source to the top and to the
    bottom: e^{iγh}, e^{iγ(H−h)}, or for a source spread over the thickness
    (``source_depth_m`` None) both :func:`mean_exp_i`. Returns
    (top P, bottom P, top S, bottom S)."""
    if source_depth_m is None:
        mean_a, mean_b = mean_exp_i(ga, thickness_m), mean_exp_i(gb, thickness_m)
        return mean_a, mean_a, mean_b, mean_b
    return (exp_i(ga, source_depth_m), exp_i(ga, thickness_m - source_depth_m),
            exp_i(gb, source_depth_m), exp_i(gb, thickness_m - source_depth_m))


def plate_coefficients(omega, k, g2, bottom, alpha, beta, mu, rho, rho2, thickness_m,
                       source_depth_m, jumps, scales):
    """C_m of :class:`.plate.ElasticIceSource` on a block: ``omega`` (freqs,),
    ``k`` (nodes,), the water's ``g2`` and ``bottom`` (freqs, nodes)
    (:func:`.wavenumber.water_waves`); the plate's complex speeds (m/s), its
    shear modulus (Pa), its and the water's densities (kg/m³), its thickness (m); the source's
    depth (m, None: spread over the thickness); ``jumps`` (orders, 2): [u_z]
    and [σ_kz]/(ik) per unit volume; ``scales`` (orders,). Returns (orders,
    freqs, nodes)."""
    shape = g2.shape
    ga, gb = np.empty(shape, dtype=complex), np.empty(shape, dtype=complex)
    vertical_wavenumbers(omega, k, alpha, beta, ga, gb)
    ea, eb = exp_i(ga, thickness_m), exp_i(gb, thickness_m)
    paths = source_paths(ga, gb, thickness_m, source_depth_m)
    out = np.empty((jumps.shape[0],) + shape, dtype=complex)
    _coefficients(omega, k, g2, bottom, ga, gb, ea, eb, *paths, beta / alpha, mu, rho, rho2,
                  jumps, scales, out)
    return out


@numba.njit(cache=True, fastmath=_FAST)
def _coefficients(omega, k, g2, bottom, gas, gbs, eas, ebs, top_as, bottom_as, top_bs,
                  bottom_bs, speed_ratio, mu, rho, rho2, jumps, scales, out):
    ratio = speed_ratio * speed_ratio
    for i in range(omega.size):
        w = omega[i]
        rw2 = rho * w * w
        per_rw2 = _inverse(rw2)
        m2_factor = rho2 * w * w
        # the Rayleigh numerator's powers of ρω², by products (a complex
        # power is a logarithm and an exponential)
        rw4, rw6 = rw2 * rw2, rw2 * rw2 * rw2
        c3, c2, c1, c0 = (16.0 * rw2 * (ratio - 1.0), 8.0 * rw4 * (3.0 - 2.0 * ratio),
                          -8.0 * rw6, rw6 * rw2)
        per_s = 0.5 * per_rw2
        for j in range(k.size):
            kk = k[j]
            k2 = kk * kk
            ga, gb = gas[i, j], gbs[i, j]
            a = 2.0 * mu * k2 - rw2
            b = 2.0 * mu * kk * gb
            c = 2.0 * mu * kk * ga
            aa, bc = a * a, b * c
            direct, anti = aa + bc, aa - bc
            if _norm2(direct) < _norm2(anti):
                # D_R where a² and bc cancel: the polynomial of :func:`.plate._rayleigh`
                ms = mu * k2
                rayleigh = (((c3 * ms + c2) * ms + c1) * ms + c0) * _inverse(anti)
            else:
                rayleigh = direct
            per_rayleigh = _inverse(rayleigh)
            ab2, ac2 = 2.0 * a * b, 2.0 * a * c
            f11 = -anti * per_rayleigh
            f12 = -ab2 * per_rayleigh
            f21 = ac2 * per_rayleigh
            bw = bottom[i, j]
            m1 = -1j * g2[i, j] * (1.0 - bw)
            m2 = m2_factor * (1.0 + bw)
            cross = 1j * m2 * ga * rw2
            per_delta = _inverse(cross - m1 * rayleigh)
            m1d, crossd = m1 * per_delta, cross * per_delta
            b11 = m1d * anti + crossd
            b12 = -ab2 * m1d
            b21 = ac2 * m1d
            b22 = m1d * anti - crossd
            transmit = 2j * ga * rw2 * per_delta
            t1, t2 = -a * transmit, b * transmit
            ea, eb = eas[i, j], ebs[i, j]
            eab = ea * eb
            q11, q12, q21, q22 = ea * ea * f11, eab * f12, eab * f21, eb * eb * f11
            n11 = 1.0 - (q11 * b11 + q12 * b21)
            n12 = -(q11 * b12 + q12 * b22)
            n21 = -(q21 * b11 + q22 * b21)
            n22 = 1.0 - (q21 * b12 + q22 * b22)
            per_det = _inverse(n11 * n22 - n12 * n21)
            v1 = (t1 * n22 - t2 * n21) * per_det
            v2 = (t2 * n11 - t1 * n12) * per_det
            top_a, top_b = top_as[i, j], top_bs[i, j]
            along_p = ((v1 * (ea * f11 * top_a + bottom_as[i, j]) + v2 * eb * f21 * top_a)
                       * (0.5j * per_rw2 * _inverse(ga)))
            along_s = (v2 * (bottom_bs[i, j] - eb * f11 * top_b) - v1 * ea * f12 * top_b) * per_s
            for m in range(jumps.shape[0]):
                ju, jt = jumps[m, 0], jumps[m, 1]
                out[m, i, j] = scales[m] * ((a * ju - k2 * jt) * along_p
                                            + 1j * kk * (jt - 2.0 * mu * ju) * along_s)
