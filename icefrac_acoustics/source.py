"""The crack jump as an acoustic source (paper's eqs. 8–11).

Time dependence exp(−iωt): a spectrum is X(ω) = ∫ x(t) e^{iωt} dt and a delay
t₀ multiplies it by e^{iωt₀}.

A jump of length L that opens by D(t) across the ice thickness H₁ injects the
volume L·H₁·D(t). As a monopole in the ice its pressure is

    p(ω) = −iω ρ₁ Q(ω) G(ω) / 4π,

with Q the spectrum of the volume rate L·H₁·Ḋ and G the point-source field
normalised to e^{ikR}/R. Haskell's roughened ramp (eq. 10) gives Ḋ = D₀ G'(t)
with rise time T = L/v_c; the crack front running along the jump at v_c
spreads the emission over the time τ (eq. 8), and the −iω becomes the paper's
moving-crack factor (1 − e^{iωτ})/τ.

Set beside the paper's eq. 9, ``ρ₂ L H₁ U_s φ₂ e^{−iωR/c} (1 − e^{−iωτ})``:
the density there is the water's because φ₂ is a velocity potential, which
carries δ₁ = ρ₁/ρ₂ (eq. 3), so ρ₂φ₂ is our ρ₁G/4π; eq. 8's 1/τ, lost from
eq. 9, is kept, so that a short jump tends to the monopole's −iω; the sign of
the exponent follows exp(−iωt); and e^{−iωR/c} is not a separate factor,
since G carries every path's own phase.
"""
from dataclasses import dataclass
import math

import numpy as np

_PHASOR_BLOCK = 64  # see uniform_phasor


@dataclass(frozen=True)
class CrackSource:
    """How a crack jump radiates.

    Parameters
    ----------
    crack_speed_m_s : float
        Crack-front speed v_c, m/s. 430 m/s is Xie's (1994) estimate from the
        Resolute Bay records, quoted in the paper's "Analysis of acoustic
        emissions".
    roughening_amplitude : float
        Haskell's ε in eq. 10, 0 ≤ ε ≤ 1 (1 keeps the opening rate ≥ 0). The
        paper gives no value; 0.5 makes the opening rate swing between half
        and one and a half times its mean, a rough but monotonic opening.
    roughening_frequency : int
        Haskell's n in eq. 10: ripples per rise time. The paper gives no
        value; n = 3 puts the roughness peak at 3 v_c/L, about 1.1 kHz for a
        1.2 m jump, inside the band where the field records carry energy.
    """

    crack_speed_m_s: float = 430.0
    roughening_amplitude: float = 0.5
    roughening_frequency: int = 3

    def __post_init__(self):
        v = self.crack_speed_m_s
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"CrackSource.crack_speed_m_s must be positive, got {v!r}")
        e = self.roughening_amplitude
        if not (math.isfinite(e) and 0.0 <= e <= 1.0):
            raise ValueError(f"CrackSource.roughening_amplitude must be in [0, 1], got {e!r}")
        n = self.roughening_frequency
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError("CrackSource.roughening_frequency must be a whole number >= 1, "
                             f"got {n!r}")


def source_for_run(run, crack_speed_m_s=None):
    """The crack source of a floe run (its ``run.json`` as a dict), and where its speed came from.

    One crack speed for the floe and its sound: ``crack_speed_m_s`` when
    given, else the speed the floe's crack ran at (``crack_path`` →
    ``whole_record`` → ``speed_m_s``: the median of distance over time between
    consecutive breaks), else the 430 m/s of the field records.
    """
    if crack_speed_m_s is not None:
        return CrackSource(crack_speed_m_s=float(crack_speed_m_s)), "given"
    measured = ((run.get("crack_path") or {}).get("whole_record") or {}).get("speed_m_s")
    if measured:
        return CrackSource(crack_speed_m_s=float(measured)), "floe's crack (run.json)"
    return CrackSource(), "field records (Xie 1994)"


def haskell_ramp(t_s, rise_time_s, roughening_amplitude, roughening_frequency):
    """Haskell's sinusoidally roughened unit ramp G(t) (paper's eq. 10).

    G = (t − ε sin(2nπt/T)/(2nπ/T))/T on 0 ≤ t ≤ T, 0 before and 1 after.
    """
    t = np.asarray(t_s, dtype=float)
    T, eps, n = rise_time_s, roughening_amplitude, roughening_frequency
    omega_n = 2.0 * np.pi * n / T
    inside = (t - eps * np.sin(omega_n * t) / omega_n) / T
    return np.where(t < 0, 0.0, np.where(t > T, 1.0, inside))


def haskell_rate_spectrum(omega_rad_s, rise_time_s, roughening_amplitude,
                          roughening_frequency, phasor=None):
    """Spectrum of G'(t), dimensionless (paper's eq. 11 divided by D₀).

        e^{iωT/2} sinc(ωT/2) [1 − (1 − ε)(ωT/2nπ)²] / [1 − (ωT/2nπ)²]

    evaluated, with x = ωT/2, as (e^{2ix} − 1)/(2i) · (n²π² − (1 − ε)x²) /
    (x (n²π² − x²)): one exponential, taken by ``expm1``, or from ``phasor``
    (:func:`uniform_phasor`, for ω on its grid with damping σ > 0, which keeps
    x off the real axis); within 1e-3 of x = 0 and of the roughening
    frequency x = nπ, where that form is 0/0, as
    e^{ix}[sinc x + ε(−1)^{n+1} x/(nπ + x) sinc(x − nπ)]. Analytic in ω, so it
    also takes complex frequencies (see :mod:`.synthesis`).
    """
    omega = np.asarray(omega_rad_s)
    n = int(roughening_frequency)
    eps = roughening_amplitude
    if phasor is not None:
        x = 0.5 * omega * rise_time_s
        return _haskell_form(phasor(rise_time_s) - 1.0, x, n, eps)
    # A real G'(t) has X(−ω*) = X(ω)*: evaluate on Re ω ≥ 0, where nπ + x ≠ 0.
    mirror = omega.real < 0
    x = 0.5 * np.where(mirror, -np.conj(omega), omega) * rise_time_s
    near = (np.abs(x) < 1e-3) | (np.abs(x - n * np.pi) < 1e-3)
    safe = np.where(near, 1.0, x)
    spectrum = _haskell_form(np.expm1(2j * safe), safe, n, eps)
    if near.any():
        xn = x[near]
        ripple = (-1) ** (n + 1) * xn / (n * np.pi + xn) * np.sinc(xn / np.pi - n)
        spectrum[near] = np.exp(1j * xn) * (np.sinc(xn / np.pi) + eps * ripple)
    return np.where(mirror, np.conj(spectrum), spectrum)


def _haskell_form(twice_phase_minus_one, x, n, eps):
    """(e^{2ix} − 1)/(2i) · (n²π² − (1 − ε)x²) / (x (n²π² − x²))."""
    square, roughening = x * x, (n * np.pi) ** 2
    ratio = (roughening - (1.0 - eps) * square) / (x * (roughening - square))
    return ratio * twice_phase_minus_one * -0.5j


def moving_crack_factor(omega_rad_s, delay_s, shift_s=0.0, phasor=None):
    """(1 − e^{iωτ})/τ · e^{iωs}, 1/s: the running crack's spread of the emission.

    Paper's eqs. 8–9 with eq. 8's 1/τ kept; tends to −iω (a time derivative)
    as τ → 0, which is its value at τ = 0. The difference is taken by
    ``expm1``, so it keeps its digits when ωτ is small; a time shift s
    (``shift_s``, default none) comes in the same call. ``phasor``, if given,
    computes e^{iωt} for an array of times t (see :func:`uniform_phasor`); the
    factor is then (e^{iωs} − e^{iω(s+τ)})/τ, which keeps its digits as long
    as ωτ is well above the phasor's relative error.
    """
    omega = np.asarray(omega_rad_s)
    tau = np.asarray(delay_s, dtype=float)
    zero = tau == 0
    safe = np.where(zero, 1.0, tau)
    if phasor is None:
        start = np.exp(1j * omega * shift_s)
        spread = np.expm1(1j * omega * safe) / -safe * start
    else:
        start = phasor(shift_s)
        spread = (start - phasor(shift_s + safe)) / safe
    if zero.any():
        spread = np.where(zero, -1j * omega * start, spread)
    return spread


def uniform_phasor(n_freq, spacing_rad_s, damping_per_s=0.0):
    """e^{iω_m t} for ω_m = m Δω + iσ, m = 0 … n_freq − 1, as a function of t.

    t broadcasts against the frequencies as an array of them would: a
    scalar, or an array whose last axis has length 1 (it becomes the
    frequency axis). With m = jB + l (B = 64), e^{iω_m t} is
    e^{ijBΔωt} · e^{(ilΔω − σ)t}: two short tables of exponentials and one
    complex multiplication a frequency, to a few units in the last place.
    """
    rows = -(-n_freq // _PHASOR_BLOCK)
    fine = np.arange(_PHASOR_BLOCK)
    coarse = _PHASOR_BLOCK * np.arange(rows)

    def phasor(t_s):
        t = np.asarray(t_s, dtype=float)
        if t.ndim and t.shape[-1] != 1:
            raise ValueError(f"times for a phasor need a last axis of length 1, got shape "
                             f"{t.shape}")
        t = t.reshape(t.shape if t.ndim else (1,))
        step = spacing_rad_s * t
        low = np.exp(1j * step * fine - damping_per_s * t)
        high = np.exp(1j * step * coarse)
        powers = high[..., :, None] * low[..., None, :]
        return powers.reshape(t.shape[:-1] + (rows * _PHASOR_BLOCK,))[..., :n_freq]
    return phasor


def crack_delay(length_m, cos_angle, crack_speed_m_s, sound_speed_m_s):
    """τ = L(1/v_c − cos Φ/c), s (paper's τ after eq. 8).

    Φ is the angle between the jump's direction and the straight line to the
    receiver: the far end of the jump breaks L/v_c later but is L cos Φ
    closer. The paper writes +cos φ, measuring its angle from the other side.
    """
    return length_m * (1.0 / crack_speed_m_s - cos_angle / sound_speed_m_s)


def jump_spectrum(omega_rad_s, length_m, opening_m, cos_angle, medium, source=CrackSource()):
    """Source factor S(ω) of one jump: p(ω) = S(ω) G(ω) for the field G.

    S = ρ₁ H₁ L D₀ U(ω) (1 − e^{iωτ})/τ e^{iωL cosΦ/2c} / 4π, Pa·m·s, where U
    is :func:`haskell_rate_spectrum` with T = L/v_c. The phase factor moves
    the reference from the jump's start to its midpoint, where G is taken:
    the start lies L cosΦ/2 farther from the receiver. c is the water's speed.
    The product of :func:`jump_rate_spectrum` (the jump alone) and
    :func:`jump_directivity` (the jump seen from the receiver).

    Parameters
    ----------
    omega_rad_s : array_like
        Angular frequencies, rad/s; broadcast against the jump arrays.
    length_m, opening_m, cos_angle : array_like
        Jump length L (m), opening D₀ (m), and cos Φ.
    medium : Medium
    source : CrackSource
    """
    return (jump_rate_spectrum(omega_rad_s, length_m, opening_m, medium, source)
            * jump_directivity(omega_rad_s, length_m, cos_angle, medium, source))


def jump_rate_spectrum(omega_rad_s, length_m, opening_m, medium, source=CrackSource(),
                       phasor=None):
    """ρ₁ H₁ L D₀ U(ω) / 4π, kg (Pa·m·s²): the part of S(ω) that is the same for
    every receiver (the volume injected and Haskell's ramp, eqs. 10–11).
    ``phasor``: see :func:`haskell_rate_spectrum`."""
    rise = length_m / source.crack_speed_m_s
    rate = haskell_rate_spectrum(omega_rad_s, rise, source.roughening_amplitude,
                                 source.roughening_frequency, phasor)
    strength = medium.ice.density_kg_m3 * medium.ice.thickness_m * length_m * opening_m
    return strength / (4.0 * np.pi) * rate


def jump_directivity(omega_rad_s, length_m, cos_angle, medium, source=CrackSource(),
                     delay_s=0.0, phasor=None):
    """(1 − e^{iωτ})/τ · e^{iωL cosΦ/2c} · e^{iω delay}, 1/s: the part of S(ω)
    that depends on where the receiver is (eqs. 8–9), delayed by ``delay_s``
    (s, broadcast like ``cos_angle``; one exponential serves all three).
    ``phasor``: see :func:`moving_crack_factor`."""
    shift, tau = directivity_times(length_m, cos_angle, medium, source, delay_s)
    return moving_crack_factor(omega_rad_s, tau, shift, phasor)


def directivity_times(length_m, cos_angle, medium, source=CrackSource(), delay_s=0.0):
    """The shift s = L cosΦ/2c + delay and the spread τ (:func:`crack_delay`), s,
    of :func:`jump_directivity`: (e^{iωs} − e^{iω(s+τ)})/τ. c is the water's speed."""
    c = medium.water.speed_m_s
    tau = crack_delay(length_m, cos_angle, source.crack_speed_m_s, c)
    return 0.5 * length_m * cos_angle / c + delay_s, tau


def crack_normals(nx, ny, source="events"):
    """The crack normals (nx, ny) of a jump table, checked to be unit vectors
    (to 1e-3: a table's rounding), the first that is not named by its row
    (rows from 1); returned normalised."""
    nx, ny = np.asarray(nx, dtype=float), np.asarray(ny, dtype=float)
    norm = np.hypot(nx, ny)
    bad = np.flatnonzero(~(np.abs(norm - 1.0) < 1e-3))
    if bad.size:
        raise ValueError(f"{source}: the crack normal (nx, ny) of row {bad[0] + 1} is not a unit "
                         f"vector: ({nx[bad[0]]!r}, {ny[bad[0]]!r})")
    return nx / norm, ny / norm


def crack_moment_tensor(normal, volume_m3, ice):
    """M = ΔV (λ I + 2μ n nᵀ), N·m: a tensile crack of normal n opened by the
    volume ΔV in elastic ice (:class:`.medium.ElasticLayer`; λ, μ of its
    lossless speeds). n must be horizontal and unit: the jumps are vertical
    cracks through the plate. The isotropic part is (λ + 2μ/3)ΔV I, the
    explosion of the same volume (:mod:`.plate`)."""
    n = np.asarray(normal, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)):
        raise ValueError(f"crack normal must be three finite numbers (x, y, z), got {normal!r}")
    if abs(n[2]) > 1e-9 or abs(np.linalg.norm(n) - 1.0) > 1e-6:
        raise ValueError(f"crack normal must be horizontal and unit, got {normal!r}")
    mu = ice.density_kg_m3 * ice.s_speed_m_s ** 2
    lam = ice.density_kg_m3 * ice.p_speed_m_s ** 2 - 2.0 * mu
    return volume_m3 * (lam * np.eye(3) + 2.0 * mu * np.outer(n, n))


def crack_azimuthal_weight(nx, ny, dx, dy):
    """cos 2ψ = 2 (n·d̂)² − 1: the weight of a crack's order-2 field at a
    receiver, ψ the angle between the normal n and the horizontal direction d
    from the crack to the receiver (:mod:`.plate`). Broadcasts; d = 0 counts
    as along n."""
    distance = np.hypot(dx, dy)
    along = np.where(distance > 0, (nx * dx + ny * dy) / np.where(distance > 0, distance, 1.0),
                     1.0)
    return 2.0 * along ** 2 - 1.0
