"""Elastic ice: the field in the water of a source in a solid plate, or in the water under it.

Conventions as :mod:`.green`: time dependence exp(−iωt); depth z down from
the top of the ice; a field is normalised by the source's volume, so that a
volume source ΔV in an unbounded fluid of the ice's density would give
G = e^{ikR}/R, and the pressure is p = −ρ₁ω² ΔV G / 4π (ρ₁ the ice's density;
with a jump's rate spectrum this is :mod:`.source`'s p = −iωρ₁QG/4π).

The plate (0 < z < H, density ρ, speeds α, β, Lamé λ, μ; complex with
attenuation) carries P-SV waves; per horizontal wavenumber k, with
u = ∇φ + ∇×(ψ ŷ) and e^{ikx}, γ_α,β = √(k_α,β² − k²) (Im ≥ 0),

    u_z = φ' + ikψ,  σ_zz = a φ + 2iμk ψ',  σ_xz = 2iμk φ' − a ψ,
    a = 2μk² − ρω²  (= μ(2k² − k_β²)).

SH waves do not reach the water: at horizontal interfaces with no shear
traction they decouple, so only P-SV enters. Each wave is written with its
amplitude at the face it leaves (down-going at z = 0, up-going at z = H), so
every exponential is e^{iγd}, d ≥ 0, and nothing grows like e^{|γ|H}:

- Free top, σ_zz = σ_xz = 0: the down-going (P, S) leaving it are R_f times
  the up-going arriving, with b = 2μkγ_β, c = 2μkγ_α and the Rayleigh
  function D_R = a² + bc,

      R_f = −[[a² − bc, 2ab], [−2ac, a² − bc]] / D_R.

- Bottom, on the water (ζ = z − H ≥ 0): welded normal displacement and normal
  stress, no shear stress. The water's potential is T(e^{iγ₂ζ} + b_w e^{−iγ₂ζ}),
  b_w = r₂₃e^{2iγ₂H₂} the seabed's reflection (:func:`.wavenumber.water_waves`);
  with m₁ = −iγ₂(1 − b_w), m₂ = ρ₂ω²(1 + b_w) the three conditions give, by
  Cramer's rule, for down-going (P, S) arriving at the bottom,

      Δ = i m₂ γ_α ρω² − m₁ D_R,
      R_b = [[m₁(a² − bc) + i m₂γ_αρω², −2ab m₁], [2ac m₁, m₁(a² − bc) − i m₂γ_αρω²]] / Δ,
      t_b = 2iγ_αρω² (−a, b) / Δ    (the water's T per unit P and S).

  With μ → 0 these become the fluid's: R_f → −1 (pressure release),
  R_b → the ice–water pressure reflection with the water column below, and
  t_b ρ₂/ρ the transmission 1 + r₁₂ (tests/acoustics/test_plate.py).

- A source at depth h emits (P, S) amplitudes (p, s) downward and (p, −s)
  upward; with Λ = diag(e^{iγ_αH}, e^{iγ_βH}) the waves arriving at the
  bottom, w, solve (I − ΛR_fΛR_b) w = ΛR_f s↑ + s↓, where s↑ = (p e^{iγ_αh},
  −s e^{iγ_βh}) arrive at the top and s↓ = (p e^{iγ_α(H−h)}, s e^{iγ_β(H−h)})
  at the bottom; T = t_b·w, and in the water p(k, z) = ρ₂ω²T W(z), W the
  depth factor of :mod:`.wavenumber`.

The source, a moment tensor M at z = h with M_xz = M_yz = 0, is a jump of the
motion-stress vector across z = h (from σ = c:ε − Mδ and the equation of
motion, transformed in x, y): [u_z] = M_zz/(λ + 2μ), [σ_kz] = ik(M_kk −
λM_zz/(λ + 2μ)), [u_k] = [σ_zz] = 0, k along k̂ and M_kk = k̂·M·k̂. Matching
the emitted waves to these jumps,

    p = i(a[u_z] + ik[σ_kz]) / (2γ_α ρω²),   s = ([σ_kz] − 2iμk[u_z]) / (2ρω²).

- Explosion (isotropic, volume ΔV: M = KΔV I, K = λ + 2μ/3): [u_z] =
  KΔV/(λ + 2μ), [σ_kz] = ik·2μKΔV/(λ + 2μ); azimuthal order 0 only. In a
  fluid (μ = 0) it is the monopole of :mod:`.green`.
- Tensile crack of normal n (horizontal, unit), opening volume ΔV:
  M = ΔV(λI + 2μ nnᵀ), so [u_z] = λΔV/(λ + 2μ) and [σ_kz] = ikΔV(2λμ/(λ + 2μ)
  + μ + μ cos 2θ), θ the angle between k̂ and n. Integrated over the
  directions of k (∫cos 2θ e^{ikr cos(θ−φ)} dθ = −2π J₂(kr) cos 2(φ − α)),
  the field is G = ∫g₀J₀(kr)k dk + cos 2(φ − α) ∫g₂J₂(kr)k dk, φ − α the angle
  between n and the direction to the receiver, with g₀ from the first two
  terms and g₂ = +2(ρ₂/ρ)(T per [σ_kz] = 1) ikμ W.
- Normalised as above, g = −2(ρ₂/ρ)(T/ΔV) W.
- Over the thickness (a crack through the plate, its moment spread evenly):
  e^{iγh} and e^{iγ(H−h)} both average to (e^{iγH} − 1)/(iγH).

Numerics (tests/acoustics/test_plate.py):

- Below k_β H ≈ 1 the plate bends quasi-statically: its P and S evanescent
  waves decay alike, R_f and R_b grow like (k/k_β)², and the reflection form
  loses digits (1e-2 at the synthesis's lowest, damped frequency). There the
  five interface conditions on (P↓, S↓, P↑, S↑, T) are solved together by
  Gaussian elimination (:meth:`_Plate.matrix`), which keeps 1e-11; above it
  the compiled reflection form (:func:`.platekernel.plate_coefficients`) is used.
- A plate has complex modes, in conjugate pairs near its thickness
  resonances; the ones below the real k axis must stay below the contour
  (:func:`plate_contour_depth`), and the fluid stack's depth of 11/r_max
  would pass above some. They lie at small wavenumbers
  (:func:`complex_mode_reach`): beyond, the contour goes down to the fluid
  stack's depth, and its panels are as wide as the fluid's.
- The integral ends where the water's evanescent decay from its own
  wavenumber reaches e^{−36} at the receiver (:func:`water_wavenumber_limit`):
  the plate's slower waves beyond, the flexural and the ice–water interface
  wave, reach the water that weakened.
- Checks: with the shear speed → 0 the fluid ice's field; the plate's poles
  against the thin-plate flexural law (loaded and free) and Rayleigh–Lamb
  (free); reciprocity of the crack's and the explosion's coupling against a
  volume source in the water; a source in the water against the Acoustics
  Toolbox's SCOOTER (docs/acoustics.md).

A source in the water (a monopole of free field e^{ikR}/R) sees the ice from
below through its reflection R_t (:func:`ice_reflection`): the plate's, from
the five conditions with the water's incident wave, or the fluid ice's
(r₂₁ − e^{2iγ₁H})/(1 − r₂₁e^{2iγ₁H}); its field is the free field plus the
waves the ice and the seabed send back (:class:`WaterMonopole`).
"""
import numpy as np

from .wavenumber import depth_factor, vertical_wavenumber, water_waves
from .platekernel import plate_coefficients

SOURCES = ("explosion", "crack")


def _rayleigh(a, b, c, mu, k2, rho_omega2, ratio):
    """D_R = a² + bc, and where the two terms cancel (evanescent waves, k ≫ k_β)
    the same as (a⁴ − b²c²)/(a² − bc), whose numerator is the polynomial
    16μ³s³w(r − 1) + 8μ²s²w²(3 − 2r) − 8μsw³ + w⁴ (s = k², w = ρω², r = β²/α²)."""
    direct = a * a + b * c
    other = a * a - b * c
    w = rho_omega2
    ms = mu * k2
    numerator = (16.0 * ms ** 3 * w * (ratio - 1.0) + 8.0 * ms ** 2 * w ** 2 * (3.0 - 2.0 * ratio)
                 - 8.0 * ms * w ** 3 + w ** 4)
    with np.errstate(divide="ignore", invalid="ignore"):
        stable = numerator / other
    return np.where(np.abs(direct) < np.abs(other), stable, direct)


class _Plate:
    """The plate's operators at (ω, k): R_f, R_b, t_b, Λ (see the module docstring)."""

    def __init__(self, medium, omega, k, g2, bottom):
        ice = medium.ice
        alpha, beta = ice.complex_speeds()
        lam, mu = ice.lame()
        rho = ice.density_kg_m3
        self.mu, self.lam, self.rho, self.k = mu, lam, rho, k
        self.rw2 = rho * omega ** 2
        self.ga = vertical_wavenumber(omega / alpha, k)
        self.gb = vertical_wavenumber(omega / beta, k)
        k2 = k * k
        a = 2.0 * mu * k2 - self.rw2
        b = 2.0 * mu * k * self.gb
        c = 2.0 * mu * k * self.ga
        self.a, self.b, self.c = a, b, c
        rayleigh = _rayleigh(a, b, c, mu, k2, self.rw2, (beta / alpha) ** 2)
        self.rayleigh = rayleigh
        anti = a * a - b * c
        # free top
        self.f11 = -anti / rayleigh
        self.f12 = -2.0 * a * b / rayleigh
        self.f21 = 2.0 * a * c / rayleigh
        self.f22 = self.f11
        # bottom on the water
        m1 = -1j * g2 * (1.0 - bottom)
        m2 = medium.water.density_kg_m3 * omega ** 2 * (1.0 + bottom)
        self.m1, self.m2 = m1, m2
        cross = 1j * m2 * self.ga * self.rw2
        delta = cross - m1 * rayleigh
        self.delta = delta
        self.b11 = (m1 * anti + cross) / delta
        self.b12 = -2.0 * a * b * m1 / delta
        self.b21 = 2.0 * a * c * m1 / delta
        self.b22 = (m1 * anti - cross) / delta
        transmit = 2j * self.ga * self.rw2 / delta
        self.t1, self.t2 = -a * transmit, b * transmit
        h = ice.thickness_m
        self.ea = np.exp(1j * self.ga * h)
        self.eb = np.exp(1j * self.gb * h)

    def emitted(self, jump_u, jump_tau):
        """(p, s) of the jumps [u_z], [σ_kz] (arrays broadcasting against k)."""
        k, mu = self.k, self.mu
        p = 1j * (self.a * jump_u + 1j * k * jump_tau) / (2.0 * self.ga * self.rw2)
        s = (jump_tau - 2j * mu * k * jump_u) / (2.0 * self.rw2)
        return p, s

    def round_trip(self):
        """I − ΛR_fΛR_b, as (n11, n12, n21, n22)."""
        ea, eb = self.ea, self.eb
        q11, q12 = ea * self.f11 * ea, ea * self.f12 * eb
        q21, q22 = eb * self.f21 * ea, eb * self.f22 * eb
        return (1.0 - (q11 * self.b11 + q12 * self.b21), -(q11 * self.b12 + q12 * self.b22),
                -(q21 * self.b11 + q22 * self.b21), 1.0 - (q21 * self.b12 + q22 * self.b22))

    def transmitted(self, up, down):
        """T, the water's down-going amplitude, for the source waves arriving at
        the top, ``up`` = (P, S), and at the bottom, ``down``."""
        ea, eb = self.ea, self.eb
        n11, n12, n21, n22 = self.round_trip()
        r1 = ea * (self.f11 * up[0] + self.f12 * up[1]) + down[0]
        r2 = eb * (self.f21 * up[0] + self.f22 * up[1]) + down[1]
        det = n11 * n22 - n12 * n21
        w1 = (n22 * r1 - n12 * r2) / det
        w2 = (n11 * r2 - n21 * r1) / det
        return self.t1 * w1 + self.t2 * w2

    def matrix(self):
        """The five interface conditions (stress-free top; at the bottom u_z,
        σ_zz + p, σ_xz) on the amplitudes (P↓, S↓ at the top, P↑, S↑ at the
        bottom, the water's T): shape (…, 5, 5)."""
        a, b, c, ga, k = self.a, self.b, self.c, self.ga, self.k
        ea, eb = self.ea, self.eb
        one = np.ones(np.broadcast(a, k, ea, self.m1).shape)
        zero = 0.0 * one
        rows = [[a * one, -b * one, a * ea, b * eb, zero],
                [-c * one, -a * one, c * ea, -a * eb, zero],
                [1j * ga * ea, 1j * k * eb, -1j * ga * one, 1j * k * one, self.m1 * one],
                [a * ea, -b * eb, a * one, b * one, self.m2 * one],
                [-c * ea, -a * eb, c * one, -a * one, zero]]
        return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)

    def solved(self, up, down):
        """T as :meth:`transmitted`, by Gaussian elimination of :meth:`matrix`:
        slower, but kept accurate where the reflection form is not (see
        :class:`ElasticIceSource`)."""
        a, b, c, ga, k = self.a, self.b, self.c, self.ga, self.k
        (pt, st), (pb, sb) = up, down
        rhs = np.stack(np.broadcast_arrays(
            -(a * pt + b * st), -(c * pt - a * st), -1j * (ga * pb + k * sb),
            -(a * pb - b * sb), c * pb + a * sb), axis=-1)
        return np.linalg.solve(self.matrix(), rhs[..., None])[..., 4, 0]


def _paths(gamma, thickness_m, source_depth_m):
    """(to the top, to the bottom): e^{iγh}, e^{iγ(H−h)}, or for a source spread
    over the thickness (``source_depth_m`` None) both (e^{iγH} − 1)/(iγH)."""
    if source_depth_m is None:
        x = 1j * gamma * thickness_m
        mean = np.expm1(x) / x
        return mean, mean
    return (np.exp(1j * gamma * source_depth_m),
            np.exp(1j * gamma * (thickness_m - source_depth_m)))


class ElasticIceSource:
    """A source in the elastic ice, as a :class:`.wavenumber.WavenumberIntegral` takes it.

    Parameters
    ----------
    medium : Medium
        With an :class:`.medium.ElasticLayer` as its ice.
    kind : {"explosion", "crack"}
        An isotropic source (order 0) or a vertical tensile crack (orders 0
        and 2: weight the order-2 field by cos 2(φ − α), φ − α the angle
        between the crack's normal and the direction to the receiver).
    source_depth_m : float or None
        A point at this depth in the ice, m, or None: spread evenly over the
        thickness (a crack through the plate).
    """

    def __init__(self, medium, kind="explosion", source_depth_m=None):
        if not medium.elastic:
            raise ValueError("ElasticIceSource needs a medium whose ice is an ElasticLayer")
        if kind not in SOURCES:
            raise ValueError(f"kind must be one of {SOURCES}, got {kind!r}")
        if source_depth_m is not None:
            medium.check_source_depth(source_depth_m)
        self.medium, self.kind, self.source_depth_m = medium, kind, source_depth_m
        self.orders = (0,) if kind == "explosion" else (0, 2)

    def water_waves(self, omega, k):
        return water_waves(self.medium, omega, k)

    def depth_factor(self, waves, depth_m):
        return depth_factor(self.medium, *waves, depth_m)

    def _jumps(self):
        """([u_z], [σ_kz]/(ik)) per unit volume for each order, and its sign in G."""
        lam, mu = self.medium.ice.lame()
        modulus = lam + 2.0 * mu
        if self.kind == "explosion":
            bulk = lam + 2.0 * mu / 3.0
            return np.array([[bulk / modulus, 2.0 * mu * bulk / modulus]])
        return np.array([[lam / modulus, 2.0 * lam * mu / modulus + mu], [0.0, mu]])

    def coefficients(self, omega, k, waves):
        ice = self.medium.ice
        scale = 2.0 * self.medium.water.density_kg_m3 / ice.density_kg_m3
        # G = ∫g₀J₀ + cos 2(φ−α)∫g₂J₂: the order-2 term carries the −1 of −2πJ₂
        scales = np.array([-scale if m == 0 else scale for m in self.orders])
        jumps = self._jumps()
        shape = np.broadcast(omega, k, *waves).shape
        omega_b = np.broadcast_to(omega, shape)
        if omega_b.ndim == 2 and np.all(omega_b == omega_b[:, :1]) and np.all(
                np.broadcast_to(k, shape) == np.broadcast_to(k, shape)[:1]):
            alpha, beta = ice.complex_speeds()
            out = plate_coefficients(np.ascontiguousarray(omega_b[:, 0], dtype=complex),
                                     np.ascontiguousarray(np.broadcast_to(k, shape)[0],
                                                          dtype=complex),
                                     *(np.ascontiguousarray(np.broadcast_to(x, shape),
                                                            dtype=complex) for x in waves),
                                     complex(alpha), complex(beta), complex(ice.lame()[1]),
                                     ice.density_kg_m3, self.medium.water.density_kg_m3,
                                     ice.thickness_m, self.source_depth_m, jumps, scales)
        else:
            out = np.stack([s * self._transmitted(omega, k, waves, ju, 1j * k * jt)
                            for s, (ju, jt) in zip(scales, jumps)])
        # Below k_β H ≈ 1 the plate bends quasi-statically: P and S evanescent
        # waves decay alike, R_f and R_b grow like (k/k_β)² and the reflection
        # form loses digits (1e-7 at 20 Hz, 1e-2 at 0 Hz for the default
        # plate); there the five conditions are solved together instead
        # (1e-11). Above it both agree to round-off.
        static = np.abs(omega_b) * ice.thickness_m < abs(ice.complex_speeds()[1])
        if static.any():
            def few(x):
                return np.broadcast_to(x, shape)[static]
            low = _Plate(self.medium, few(omega), few(k), *(few(x) for x in waves))
            for m, (s, (ju, jt)) in enumerate(zip(scales, jumps)):
                p, q = low.emitted(ju, 1j * low.k * jt)
                up, down = self._source_waves(low, p, q)
                out[m][static] = s * low.solved(up, down)
        return out

    def _source_waves(self, plate, p, s):
        top_a, bottom_a = _paths(plate.ga, self.medium.ice.thickness_m, self.source_depth_m)
        top_b, bottom_b = _paths(plate.gb, self.medium.ice.thickness_m, self.source_depth_m)
        return (p * top_a, -s * top_b), (p * bottom_a, s * bottom_b)

    def _transmitted(self, omega, k, waves, jump_u, jump_tau):
        plate = _Plate(self.medium, omega, k, *waves)
        p, s = plate.emitted(jump_u, jump_tau)
        return plate.transmitted(*self._source_waves(plate, p, s))

    @property
    def shallow_contour(self):
        return plate_contour_depth(self.medium.ice), complex_mode_reach(self.medium.ice)

    def wavenumber_limit(self, omega):
        return water_wavenumber_limit(self.medium, omega)

    def separation_m(self, receiver_depth_m):
        return receiver_depth_m - self.medium.ice_bottom_m


def dispersion(medium, omega, k):
    """The determinant of the five interface conditions (:meth:`_Plate.matrix`)
    at (ω, k): zero at the stack's guided waves (the plate's, loaded by the
    water over its seabed), free of poles; real for real k beyond every wave
    of a lossless stack."""
    g2, bottom = water_waves(medium, omega, k)
    return np.linalg.det(_Plate(medium, omega, k, g2, bottom).matrix())


def rayleigh_speed(ice):
    """Speed of Rayleigh's wave on the free face of the (lossless) ice, m/s."""
    sa, sb = 1.0 / ice.p_speed_m_s, 1.0 / ice.s_speed_m_s

    def rayleigh(s):
        return (2 * s * s - sb * sb) ** 2 - 4 * s * s * np.sqrt(s * s - sa * sa) * np.sqrt(
            s * s - sb * sb)
    return 1.0 / _bisect(rayleigh, sb * (1 + 1e-12), 2.0 * sb)


def scholte_speed(medium):
    """Speed of the interface wave between the (lossless) ice and a water
    half-space, m/s: slower than the water and than Rayleigh's wave. The
    fluid-loaded plate's flexural wave tends to it at high frequency."""
    ice = medium.ice
    rho, rho2 = ice.density_kg_m3, medium.water.density_kg_m3
    mu = rho * ice.s_speed_m_s ** 2
    sa, sb, s2 = 1.0 / ice.p_speed_m_s, 1.0 / ice.s_speed_m_s, 1.0 / medium.water.speed_m_s

    def interface(s):
        na, nb, n2 = (np.sqrt(s * s - x * x) for x in (sa, sb, s2))
        return rho * rho2 * na + mu ** 2 * n2 * ((2 * s * s - sb * sb) ** 2 - 4 * s * s * na * nb)
    low = max(s2, 1.0 / rayleigh_speed(ice)) * (1 + 1e-12)
    high = 2.0 * low
    while interface(high) > 0:
        high *= 2.0
    return 1.0 / _bisect(interface, low, high)


def bending_stiffness(ice):
    """D = E H³ / (12 (1 − ν²)), N·m, of the (lossless) plate."""
    nu = ice.poissons_ratio
    young = 2.0 * ice.density_kg_m3 * ice.s_speed_m_s ** 2 * (1.0 + nu)
    return young * ice.thickness_m ** 3 / (12.0 * (1.0 - nu ** 2))


def flexural_wavenumber(medium, omega_rad_s, loaded=True):
    """The thin-plate (Kirchhoff) flexural wavenumber, rad/m, at real ω > 0:
    D k⁴ = ρH ω² free, D k⁴ = ρH ω² + ρ₂ω²/√(k² − k₂²) on a water half-space
    (the water's added mass; the wave slower than the water)."""
    ice = medium.ice
    omega = np.abs(np.asarray(omega_rad_s, dtype=complex)).astype(float)
    d, mass = bending_stiffness(ice), ice.density_kg_m3 * ice.thickness_m
    free = (mass * omega ** 2 / d) ** 0.25
    if not loaded:
        return free
    k2 = omega / medium.water.speed_m_s
    rho2 = medium.water.density_kg_m3

    def excess(k):
        return d * k ** 4 - mass * omega ** 2 - rho2 * omega ** 2 / np.sqrt(k * k - k2 * k2)
    low = k2 * (1 + 1e-12) + 1e-300
    high = np.maximum(free, k2) * 4.0 + 1.0
    return _bisect(excess, low, high)


def coincidence_frequency(medium):
    """Where the free thin plate's flexural wave runs at the water's speed, Hz:
    c₂²/(2π) √(ρH/D)."""
    ice = medium.ice
    return (medium.water.speed_m_s ** 2 / (2 * np.pi)
            * np.sqrt(ice.density_kg_m3 * ice.thickness_m / bending_stiffness(ice)))


def water_wavenumber_limit(medium, omega):
    """|ω| / (the slower of the water and the seabed), rad/m. Beyond it the
    plate's own slow waves (flexural, the ice–water interface wave) are still
    there, but in the water everything decays like e^{−√(k² − k₂²)ζ} on its way
    down, ζ the receiver's depth below the ice: the integral stops where that
    is e^{−36} (:mod:`.wavenumber`)."""
    return np.abs(omega) / min(medium.water.speed_m_s, medium.seafloor.speed_m_s)


def plate_contour_depth(ice):
    """0.26/H, rad/m: how far below the real k axis the contour may pass
    where Re k < :func:`complex_mode_reach`. A
    plate has complex modes in conjugate pairs near its thickness resonances;
    those below the axis must stay below the contour, which then picks up no
    growing residue. Measured for the default plate at the synthesis's
    complex frequencies (ω + 17i, 0–10 kHz): none above the contour's corner
    leg and its depth closer than 0.30 rad/m (0.52/H); the field checked
    against a contour three times shallower at 17/s and 8.8/s (windows of
    0.2 and 0.4 s). Less damping brings them nearer: at 4.4/s (0.8 s) the
    field near 1.37 kHz is off by 4e-3, so :func:`.synthesis.synthesize`
    keeps elastic windows to 0.41 s.

    Other plates (benchmarks/bench_plate_modes.py, docs/acoustics.md):
    0.3 to 4 m, Poisson's ratio 0.24 to 0.42, with and without attenuation,
    under 8, 28 and 100 m of water on mud, sand and rock, at 17.12/s and
    8.56/s (windows of 0.2 and 0.41 s) every 4.88 and 2.44 Hz to 10 kHz
    (0.3 and 0.6 m to 24 kHz): no zero of :func:`dispersion` between the
    axis and the contour (argument principle). In units of 1/H the modes
    near the contour sit alike on every plate, at Re k H < 0.8 and below
    the corner's ray (Im k = −Re k/2, the contour's first leg, down to this
    depth at Re k = 2 × 0.26/H) rather than under the leg beyond: 0.03/H
    below it at the least (0.3 m plate under 8 m of water, 8.56/s,
    7,981 Hz, kH = 0.46 − 0.27i; 0.10/H for the default plate), the
    flexural pole at 0 Hz 0.02/H; none above the ray continued to the
    reach. The field against a contour three times shallower: 5e-7 of its
    largest |G| at worst (0 Hz on the 0.3 m plates), 2.4e-9 elsewhere."""
    return 0.26 / ice.thickness_m


def complex_mode_reach(ice):
    """2.5/H, rad/m: the plate's complex modes below the real k axis lie at
    Re k < 2.5/H. Measured for the default plate at the synthesis's complex
    frequencies (ω + 17.08i and ω + 8.8i, 0–10 kHz, and ω + 17.08i to
    24 kHz): the determinant's zeros in 0 > Im k > −2.2 rad/m (winding
    numbers on a 0.02 rad/m grid), all at Re k ≤ 1.27 rad/m (2.2/H). Beyond
    that the contour may go as deep as the fluid stack's, 11/r_max. On the
    other plates of :func:`plate_contour_depth` the zeros within twice its
    depth of the axis lie at Re k H ≤ 0.75, and none lies between the axis
    and the contour beyond the reach, down to the fluid stack's 0.94 rad/m
    (r_max = 11.75 m) or its deepest, 2 rad/m."""
    return 2.5 / ice.thickness_m


def _bisect(f, low, high, steps=200):
    """A root of f between low and high (where f changes sign), elementwise."""
    low, high = np.broadcast_arrays(np.asarray(low, dtype=float), np.asarray(high, dtype=float))
    low, high = low.copy(), high.copy()
    f_low = f(low)
    for _ in range(steps):
        mid = 0.5 * (low + high)
        f_mid = f(mid)
        same = np.sign(f_mid) == np.sign(f_low)
        low = np.where(same, mid, low)
        f_low = np.where(same, f_mid, f_low)
        high = np.where(same, high, mid)
        if np.all(high - low <= 1e-14 * np.abs(high)):
            break
    result = 0.5 * (low + high)
    return result.item() if result.ndim == 0 else result


def ice_reflection(medium, omega, k):
    """R_t: the ice's reflection of an up-going wave in the water, at the
    ice–water interface (pressure, per unit incident).

    Fluid ice: (r₂₁ − e^{2iγ₁H})/(1 − r₂₁ e^{2iγ₁H}) (the pressure-release top
    seen through the layer). Elastic ice: the five conditions of
    :meth:`_Plate.matrix` with the water's incident wave (solved together:
    the reflection form of the plate loses digits at low frequency, see
    :class:`ElasticIceSource`).
    """
    g2 = vertical_wavenumber(omega / medium.water.speed_m_s, k)
    rho2 = medium.water.density_kg_m3
    if not medium.elastic:
        ice = medium.ice
        g1 = vertical_wavenumber(omega / ice.speed_m_s, k)
        r21 = (ice.density_kg_m3 * g2 - rho2 * g1) / (ice.density_kg_m3 * g2 + rho2 * g1)
        twice = np.exp(2j * g1 * ice.thickness_m)
        return (r21 - twice) / (1.0 - r21 * twice)
    plate = _Plate(medium, omega, k, g2, np.zeros_like(g2))
    # the five conditions with the water's incident wave on the right and its
    # reflection R in the place of T: u_z − iγ₂R = −iγ₂, σ_zz + ρ₂ω²R = −ρ₂ω²
    zero = np.zeros(np.broadcast(plate.a, plate.m1).shape, dtype=complex)
    rhs = np.stack([zero, zero, plate.m1 + zero, -plate.m2 + zero, zero], axis=-1)
    return np.linalg.solve(plate.matrix(), rhs[..., None])[..., 4, 0]


class WaterMonopole:
    """A unit monopole in the water under fluid or elastic ice, as a
    :class:`.wavenumber.WavenumberIntegral` takes it: the waves the ice (R_t,
    :func:`ice_reflection`) and the seabed (r₂₃) send back,

        g = D₀ e^{iγ₂ζ} + U_H e^{iγ₂(H₂−ζ)},
        D₀ = (i/γ₂) R_t [e^{iγ₂ζ_s} + r₂₃ e^{iγ₂(2H₂−ζ_s)}] / (1 − R_t r₂₃ e^{2iγ₂H₂}),
        U_H = (i/γ₂) r₂₃ [e^{iγ₂(H₂−ζ_s)} + R_t e^{iγ₂(H₂+ζ_s)}] / (1 − R_t r₂₃ e^{2iγ₂H₂}),

    ζ, ζ_s the receiver's and the source's depths below the ice (the sums of
    the waves leaving the top and the bottom of the water). The free field
    e^{ik₂R}/R is not in it: :func:`.green.point_source_field` adds it.
    """

    orders = (0,)

    def __init__(self, medium, source_depth_m):
        medium.check_receiver_depth(source_depth_m)
        self.medium, self.source_depth_m = medium, source_depth_m

    def water_waves(self, omega, k):
        m = self.medium
        g2 = vertical_wavenumber(omega / m.water.speed_m_s, k)
        g3 = vertical_wavenumber(m.seafloor.wavenumber(omega), k)
        rho2, rho3 = m.water.density_kg_m3, m.seafloor.density_kg_m3
        r23 = (rho3 * g2 - rho2 * g3) / (rho3 * g2 + rho2 * g3)
        top = ice_reflection(m, omega, k)
        h2, zs = m.water.thickness_m, self.source_depth_m - m.ice_bottom_m
        ring = 1.0 - top * r23 * np.exp(2j * g2 * h2)
        down = 1j / g2 * top * (np.exp(1j * g2 * zs) + r23 * np.exp(1j * g2 * (2 * h2 - zs))) / ring
        up = 1j / g2 * r23 * (np.exp(1j * g2 * (h2 - zs)) + top * np.exp(1j * g2 * (h2 + zs))) / ring
        return g2, down, up

    def coefficients(self, omega, k, waves):
        return np.ones((1,) + waves[0].shape, dtype=complex)

    def depth_factor(self, waves, depth_m):
        g2, down, up = waves
        zeta = depth_m - self.medium.ice_bottom_m
        return (down * np.exp(1j * g2 * zeta)
                + up * np.exp(1j * g2 * (self.medium.water.thickness_m - zeta)))

    @property
    def shallow_contour(self):
        ice = self.medium.ice
        return (plate_contour_depth(ice), complex_mode_reach(ice)) if self.medium.elastic else None

    def wavenumber_limit(self, omega):
        if self.medium.elastic:
            return water_wavenumber_limit(self.medium, omega)
        m = self.medium
        return np.abs(omega) / min(m.ice.speed_m_s, m.water.speed_m_s, m.seafloor.speed_m_s)

    def separation_m(self, receiver_depth_m):
        m = self.medium
        zs, z = self.source_depth_m - m.ice_bottom_m, receiver_depth_m - m.ice_bottom_m
        return min(z + zs, 2.0 * m.water.thickness_m - z - zs)
