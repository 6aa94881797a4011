"""Field of a unit monopole in the ice, received in the water (paper's eqs. 2–7).

Conventions: time dependence exp(−iωt); a unit monopole's field is normalised
so that in an unbounded medium it would be exp(ikR)/R (the paper's eq. 2 with
the source term −4πδ). Depths z are measured down from the top of the ice;
the top surface is pressure-release.

The field is a wavenumber integral (the paper's eq. 3),

    G(r, z) = ∫₀^∞ g(k, z) J₀(kr) k dk,

where the depth-dependent Green's function g solves g'' + γ_j² g = −2δ(z − h)
with γ_j = √(k_j² − k²), Im γ_j ≥ 0, g = 0 at z = 0, and pressure and
(1/ρ)∂g/∂z continuous at both interfaces.

Three ways to evaluate it (``model``):

``"exact"``
    Numerical integration of the three-layer integral along a contour below
    the real k axis: with exp(−iωt) the trapped modes' poles sit on or just
    above the axis, and a path k = u − iε keeps every pole and branch point at
    least ε away. All reflection coefficients and exponentials are written so
    that nothing grows like exp(|γ|H) (see :func:`three_layer_kernel`). The
    integration itself, for many receiver depths and ranges at once, is
    :mod:`.wavenumber`'s.
``"asymptotic"``
    The paper's stationary-phase result (eq. 7): the whole three-layer kernel
    evaluated at the direct ray's horizontal wavenumber k₀, with the phase of
    the direct ice-and-water path as the rapidly varying part.
``"two-layer"``
    Farmer and Xie's ice over a water half-space, integrated exactly; its
    kernel is written in the classical standing-wave form, independently of
    the three-layer one, so that the two check each other.
"""
import numpy as np

from .plate import ElasticIceSource, WaterMonopole
from .wavenumber import WavenumberIntegral, depth_factor, vertical_wavenumber, water_waves

MODELS = ("exact", "asymptotic", "two-layer")


def fluid_ice_coefficient(medium, omega, k, source_depth_m, g2=None, bottom=None):
    """C(k) of :func:`three_layer_kernel`: g = C W, W the water's depth factor
    (:func:`.wavenumber.depth_factor`); depends on neither receiver depth nor
    range. ``g2``, ``bottom``: :func:`.wavenumber.water_waves`, if at hand."""
    g1 = vertical_wavenumber(omega / medium.ice.speed_m_s, k)
    if g2 is None:
        g2, bottom = water_waves(medium, omega, k)
    rho1, rho2 = medium.ice.density_kg_m3, medium.water.density_kg_m3
    h1, h = medium.ice.thickness_m, source_depth_m
    r12 = (rho2 * g1 - rho1 * g2) / (rho2 * g1 + rho1 * g2)
    above = np.exp(1j * g1 * h)          # source to the top
    below = np.exp(1j * g1 * (h1 - h))   # source to the ice's bottom
    denominator = 1.0 + r12 * bottom + (r12 + bottom) * (above * below) ** 2
    return 1j / g1 * below * (1.0 - above ** 2) * (1.0 + r12) / denominator


def three_layer_kernel(medium, omega, k, source_depth_m, receiver_depth_m):
    """Depth Green's function g(k) in the water for a source in the ice.

    Derived from the interface conditions, in reflection-coefficient form:

        g = (i/γ₁) e^{iγ₁(H₁−h)} (1 − e^{2iγ₁h}) (1 + r₁₂)
            · [e^{iγ₂ζ} + r₂₃ e^{iγ₂(2H₂−ζ)}]
            / [1 + r₁₂ r₂₃ e^{2iγ₂H₂} + (r₁₂ + r₂₃ e^{2iγ₂H₂}) e^{2iγ₁H₁}],

    with ζ = z − H₁, r_ij = (ρ_jγ_i − ρ_iγ_j)/(ρ_jγ_i + ρ_iγ_j) the pressure
    reflection coefficient of interface ij seen from layer i, and the factor
    (1 − e^{2iγ₁h}) the pressure-release image. Every exponential has
    Im(exponent) ≥ 0, so thin layers cannot overflow. This is the paper's
    eq. 3 (which uses the velocity potential ρφ, hence its extra δ₁ = ρ₁/ρ₂)
    with the dropped γ₃ of eq. 4 restored: its S equals −1/Y, where
    Y = (γ₂ tan γ₂H₂ + iδ₂γ₃)/(γ₂ − iδ₂γ₃ tan γ₂H₂) and δ₂ = ρ₂/ρ₃. The
    bracket is the water's depth factor W; the rest, :func:`fluid_ice_coefficient`,
    is the same at every receiver depth.

    Parameters
    ----------
    medium : Medium
    omega : array_like
        Angular frequency, rad/s; broadcasts against ``k``.
    k : array_like
        Horizontal wavenumber, rad/m (complex on the integration contour).
    source_depth_m, receiver_depth_m : float
        Source depth in the ice and receiver depth in the water, m.
    """
    g2, bottom = water_waves(medium, omega, k)
    return (fluid_ice_coefficient(medium, omega, k, source_depth_m, g2, bottom)
            * depth_factor(medium, g2, bottom, receiver_depth_m))


def two_layer_kernel(medium, omega, k, source_depth_m, receiver_depth_m):
    """Farmer and Xie's g(k): ice over a water half-space (no seafloor).

    Standing-wave form, from g = A sin γ₁z above the source, the ice's
    interface condition below it and a downgoing wave e^{iγ₂ζ} in the water:

        g = 2 sin(γ₁h) e^{iγ₂ζ} / (γ₁ cos γ₁H₁ − iδ₁γ₂ sin γ₁H₁),  δ₁ = ρ₁/ρ₂.

    Same parameters as :func:`three_layer_kernel`; ``medium.seafloor`` is ignored.
    """
    return (_two_layer_coefficient(medium, omega, k, source_depth_m)
            * np.exp(1j * vertical_wavenumber(omega / medium.water.speed_m_s, k)
                     * (receiver_depth_m - medium.ice_bottom_m)))


def _two_layer_coefficient(medium, omega, k, source_depth_m):
    k1 = omega / medium.ice.speed_m_s
    k2 = omega / medium.water.speed_m_s
    g1, g2 = vertical_wavenumber(k1, k), vertical_wavenumber(k2, k)
    delta1 = medium.ice.density_kg_m3 / medium.water.density_kg_m3
    h1 = medium.ice.thickness_m
    return (2.0 * np.sin(g1 * source_depth_m)
            / (g1 * np.cos(g1 * h1) - 1j * delta1 * g2 * np.sin(g1 * h1)))


class FluidIceMonopole:
    """A unit monopole at ``source_depth_m`` in the fluid ice, as a
    :class:`.wavenumber.WavenumberIntegral` takes it: one order (m = 0),
    C from :func:`fluid_ice_coefficient` (or Farmer and Xie's, ``two_layer``:
    then the water has no seabed, b = 0).
    """

    orders = (0,)

    def __init__(self, medium, source_depth_m, two_layer=False):
        medium.check_source_depth(source_depth_m)
        self.medium, self.source_depth_m, self.two_layer = medium, source_depth_m, two_layer

    def water_waves(self, omega, k):
        if self.two_layer:
            g2 = vertical_wavenumber(omega / self.medium.water.speed_m_s, k)
            return g2, np.zeros_like(g2)
        return water_waves(self.medium, omega, k)

    def depth_factor(self, waves, depth_m):
        return depth_factor(self.medium, *waves, depth_m)

    def coefficients(self, omega, k, waves):
        if self.two_layer:
            return _two_layer_coefficient(self.medium, omega, k, self.source_depth_m)[None]
        return fluid_ice_coefficient(self.medium, omega, k, self.source_depth_m, *waves)[None]

    def wavenumber_limit(self, omega):
        """|ω| / (the slowest speed in the stack), rad/m: no wave of the fluid
        stack is slower than its slowest layer."""
        m = self.medium
        slowest = min(m.ice.speed_m_s, m.water.speed_m_s, m.seafloor.speed_m_s)
        return np.abs(omega) / slowest

    def separation_m(self, receiver_depth_m):
        return receiver_depth_m - self.source_depth_m


def direct_ray_parameter(medium, range_m, source_depth_m, receiver_depth_m):
    """Horizontal slowness p, s/m, of the straight-through ice-and-water ray.

    Solves r = p(H₁ − h)/√(1/α₁² − p²) + pζ/√(1/α₂² − p²) (Snell's law; the
    paper's stationary point k₀ = k₁ cos θ₁ = k₂ cos θ₂ is k₀ = ωp). A source
    at the ice's bottom (h = H₁) has no ice leg: its ray is the water's out
    to ζ tan θc, and beyond that the lateral wave's p = 1/α₁.
    """
    a1, a2 = medium.ice.speed_m_s, medium.water.speed_m_s
    d1 = medium.ice_bottom_m - source_depth_m
    d2 = receiver_depth_m - medium.ice_bottom_m
    p_hi = np.full(np.shape(range_m), 1.0 / max(a1, a2))
    p_lo = np.zeros_like(p_hi)
    for _ in range(80):  # bisection: the offset is monotonic in p
        p = 0.5 * (p_lo + p_hi)
        offset = p * d2 / np.sqrt(a2 ** -2 - p ** 2)
        if d1 > 0:
            offset = offset + p * d1 / np.sqrt(a1 ** -2 - p ** 2)
        too_far = offset > range_m
        p_hi = np.where(too_far, p, p_hi)
        p_lo = np.where(too_far, p_lo, p)
    return 0.5 * (p_lo + p_hi)


def stationary_phase(medium, omega, range_m, source_depth_m, receiver_depth_m):
    """Paper's eq. 7: G ≈ √(k₀/(r|Ψ''|)) g(k₀) e^{i(k₀r − π/2)}.

    From G = ½∫ g(k) H₀⁽¹⁾(kr) k dk over the whole real axis, the large-kr
    form of H₀⁽¹⁾, and the phase Ψ(k) = kr + γ₁(H₁ − h) + γ₂ζ of the direct
    path, stationary at k₀, where Ψ'' = −(H₁ − h)k₁²/γ₁³ − ζk₂²/γ₂³.
    """
    omega = omega[:, None]
    r = range_m[None, :]
    k0 = omega * direct_ray_parameter(medium, r, source_depth_m, receiver_depth_m)
    k1 = omega / medium.ice.speed_m_s
    k2 = omega / medium.water.speed_m_s
    g1, g2 = np.sqrt(k1 ** 2 - k0 ** 2), np.sqrt(k2 ** 2 - k0 ** 2)
    curvature = ((medium.ice_bottom_m - source_depth_m) * k1 ** 2 / g1 ** 3
                 + (receiver_depth_m - medium.ice_bottom_m) * k2 ** 2 / g2 ** 3)
    g = three_layer_kernel(medium, omega, k0, source_depth_m, receiver_depth_m)
    return np.sqrt(k0 / (r * curvature)) * g * np.exp(1j * (k0 * r - 0.5 * np.pi))


class TransferFunction:
    """The field of a unit source at one receiver depth, for many ranges.

    Built once per run (for the exact models this evaluates the wavenumber
    kernel at every frequency), then called with arrays of ranges.

    Parameters
    ----------
    medium : Medium
    freq_hz : 1-D array_like
        Frequencies, Hz (> 0).
    source_depth_m : float
        Source depth, m: in the ice (a monopole in fluid ice, an explosion in
        elastic ice, :class:`.plate.ElasticIceSource`) or in the water (a
        monopole, :class:`.plate.WaterMonopole`; ``model="exact"`` only).
    receiver_depth_m : float
        Receiver depth, in the water, m.
    model : {"exact", "asymptotic", "two-layer"}
        The last two are the paper's fluid ice's alone.
    max_range_m : float
        The largest horizontal range it will be called with, m; it sets the
        integration contour.
    damping_per_s : float
        σ ≥ 0, 1/s: evaluate at the complex frequencies ω = 2πf + iσ, the
        spectrum of the response times e^{−σt} (used by :mod:`.synthesis`
        against wrap-around); with σ > 0, f = 0 is allowed.
    """

    def __init__(self, medium, freq_hz, source_depth_m, receiver_depth_m, model="exact",
                 max_range_m=100.0, damping_per_s=0.0):
        if model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {model!r}")
        if not (np.isfinite(damping_per_s) and damping_per_s >= 0):
            raise ValueError(f"damping_per_s must be >= 0, got {damping_per_s!r}")
        freq_hz = np.atleast_1d(np.asarray(freq_hz, dtype=float))
        lowest_ok = (freq_hz >= 0) if damping_per_s > 0 else (freq_hz > 0)
        if freq_hz.ndim != 1 or not np.all(np.isfinite(freq_hz) & lowest_ok):
            raise ValueError("freq_hz must be a 1-D array of positive, finite frequencies")
        if not (np.isfinite(max_range_m) and max_range_m > 0):
            raise ValueError(f"max_range_m must be positive, got {max_range_m!r}")
        in_water = medium.source_layer(source_depth_m) == "water"
        medium.check_receiver_depth(receiver_depth_m)
        if model != "exact" and (medium.elastic or in_water):
            raise ValueError(f"model {model!r} is the paper's, for a source in fluid ice; "
                             "elastic ice and sources in the water take model='exact'")
        self.medium, self.freq_hz, self.model = medium, freq_hz, model
        self.omega = 2.0 * np.pi * freq_hz + 1j * damping_per_s
        self.source_depth_m, self.receiver_depth_m = source_depth_m, receiver_depth_m
        self.in_water = in_water
        if model == "asymptotic":
            self._integral = None
            return
        if in_water:
            kernel = WaterMonopole(medium, source_depth_m)
        elif medium.elastic:
            kernel = ElasticIceSource(medium, "explosion", source_depth_m)
        else:
            kernel = FluidIceMonopole(medium, source_depth_m, two_layer=model == "two-layer")
        self._integral = WavenumberIntegral(kernel, self.omega, [receiver_depth_m],
                                            max_range_m)

    def free_field(self, range_m):
        """e^{ik₂R}/R of a source in the water (0 for one in the ice), (n_freq, n_range)."""
        if not self.in_water:
            return 0.0
        slant = np.hypot(range_m, self.receiver_depth_m - self.source_depth_m)
        k2 = self.omega[:, None] / self.medium.water.speed_m_s
        return np.exp(1j * k2 * slant[None, :]) / slant[None, :]

    def for_ranges(self, count):
        """This field as a callable for ``count`` ranges in all (many calls).

        Itself (the direct sum: one Bessel table per range), or, when its
        range grid has fewer points than ``count``, the grid's interpolation
        (:class:`.wavenumber.RangeGrid`, 1e-9 of the direct sum), its table
        made now.
        """
        if self._integral is None:
            return self
        grid = self._integral.range_grid()
        if grid.points >= count:
            return self
        return _OnGrid(self, grid)

    def __call__(self, range_m):
        """G on the grid (freq_hz × range_m), 1/m, shape (n_freq, n_range)."""
        range_m = _checked_ranges(range_m)
        if self._integral is None:
            return stationary_phase(self.medium, self.omega, range_m,
                                    self.source_depth_m, self.receiver_depth_m)
        return self._integral.direct(self.receiver_depth_m, range_m)[0] + self.free_field(range_m)


def _checked_ranges(range_m):
    range_m = np.atleast_1d(np.asarray(range_m, dtype=float))
    if range_m.ndim != 1 or not np.all(np.isfinite(range_m) & (range_m > 0)):
        raise ValueError("range_m must be a 1-D array of positive, finite ranges")
    return range_m


class _OnGrid:
    """A :class:`TransferFunction` through its :class:`.wavenumber.RangeGrid`:
    (n_freq, n_range)."""

    def __init__(self, transfer, grid):
        self.transfer, self.grid, self.points = transfer, grid, grid.points
        grid.tables(transfer.receiver_depth_m)

    def __call__(self, range_m):
        range_m = _checked_ranges(range_m)
        return (self.grid(self.transfer.receiver_depth_m, range_m).T
                + self.transfer.free_field(range_m))


def field_table(medium, freq_hz, range_m, source_depth_m, receiver_depth_m, model="exact"):
    """A unit source's field on the outer grid of frequencies and ranges.

    Returns
    -------
    ndarray, complex, shape (len(freq_hz), len(range_m))
        G normalised to exp(ikR)/R, 1/m. See :class:`TransferFunction`.
    """
    range_m = np.atleast_1d(np.asarray(range_m, dtype=float))
    # Bad ranges (none, NaN, ≤ 0) are refused by the call below, by name.
    max_range = float(np.nanmax(range_m)) if range_m.size else 1.0
    return TransferFunction(medium, freq_hz, source_depth_m, receiver_depth_m, model,
                            max_range_m=max_range if max_range > 0 else 1.0)(range_m)


def point_source_field(medium, freq_hz, range_m, source_depth_m, receiver_depth_m,
                       model="exact"):
    """Complex pressure of a unit point source at a receiver in the water.

    Parameters
    ----------
    medium : Medium
        Fluid ice (:class:`.medium.Layer`) or elastic (:class:`.medium.ElasticLayer`).
    freq_hz : array_like
        Frequencies, Hz (> 0).
    range_m : array_like
        Horizontal distances, m (> 0); broadcast against ``freq_hz``.
    source_depth_m : float
        Source depth, m, measured down from the top of the ice: in the ice or
        in the water. In the water, and in fluid ice, the source is a
        monopole; in elastic ice an explosion: the moment tensor K ΔV I of a
        volume ΔV (K = λ + 2μ/3 the ice's bulk modulus), the same volume
        source as the fluid's monopole, to which it tends as the shear speed
        goes to zero (:mod:`.plate`).
    receiver_depth_m : float
        Receiver depth in the water, m.
    model : {"exact", "asymptotic", "two-layer"}
        See the module docstring; the last two for fluid ice and a source in it.

    Returns
    -------
    ndarray, complex
        The field, normalised so that the same source in an unbounded fluid
        (the ice's density for a source in the ice, the water for one in the
        water) would give exp(ikR)/R (1/m): the pressure is −ρω²ΔV G/4π,
        time dependence exp(−iωt); shape of the broadcast.
    """
    freq_hz, range_m = np.broadcast_arrays(np.asarray(freq_hz, dtype=float),
                                           np.asarray(range_m, dtype=float))
    freqs, fi = np.unique(freq_hz, return_inverse=True)
    ranges, ri = np.unique(range_m, return_inverse=True)
    table = field_table(medium, freqs, ranges, source_depth_m, receiver_depth_m, model)
    return table[fi.reshape(freq_hz.shape), ri.reshape(range_m.shape)]
