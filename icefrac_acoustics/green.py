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
    that nothing grows like exp(|γ|H) (see :func:`three_layer_kernel`).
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
from scipy import sparse, special

MODELS = ("exact", "asymptotic", "two-layer")

# Gauss–Legendre panels: 16 nodes span two periods of J0(k r_max) (or two
# contour depths, whichever is shorter); the leg from k = 0 down to the
# contour gets four panels. Measured: 1e-11 relative to a 48-node reference.
_NODES_PER_PANEL = 16
_PERIODS_PER_PANEL = 2.0
_CORNER_PANELS = 4
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_NODES_PER_PANEL)
# J0 on the contour grows like exp(ε r); allowing exp(6.9) = 1e3 costs three of
# the sixteen digits of double precision.
_CONTOUR_GROWTH = 6.9
_MAX_CONTOUR_DEPTH = 2.0  # rad/m
# Beyond the largest propagating wavenumber the integrand decays like
# exp(−k |z − h|); integrating until that is exp(−32) leaves it below the
# exp(ε r) growth by ten decades.
_EVANESCENT_DECADES = 32.0
# Range grid (see _RangeGrid): twice the Nyquist density, 16-point stencils.
_GRID_OVERSAMPLING = 2.0
_STENCIL = 16


def vertical_wavenumber(kj, k):
    """γ = √(kj² − k²) on the branch Im γ ≥ 0 (outgoing or decaying)."""
    gamma = np.sqrt(np.asarray(kj, dtype=complex) ** 2 - np.asarray(k, dtype=complex) ** 2)
    return np.where(gamma.imag < 0, -gamma, gamma)


def _layer_wavenumbers(medium, omega):
    k1 = omega / medium.ice.speed_m_s
    k2 = omega / medium.water.speed_m_s
    k3 = medium.seafloor.wavenumber(omega)
    return k1, k2, k3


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
    Y = (γ₂ tan γ₂H₂ + iδ₂γ₃)/(γ₂ − iδ₂γ₃ tan γ₂H₂) and δ₂ = ρ₂/ρ₃.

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
    k1, k2, k3 = _layer_wavenumbers(medium, omega)
    g1, g2, g3 = (vertical_wavenumber(kj, k) for kj in (k1, k2, k3))
    rho1, rho2, rho3 = (medium.ice.density_kg_m3, medium.water.density_kg_m3,
                        medium.seafloor.density_kg_m3)
    h1, h2 = medium.ice.thickness_m, medium.water.thickness_m
    h, zeta = source_depth_m, receiver_depth_m - h1
    r12 = (rho2 * g1 - rho1 * g2) / (rho2 * g1 + rho1 * g2)
    r23 = (rho3 * g2 - rho2 * g3) / (rho3 * g2 + rho2 * g3)
    bottom = r23 * np.exp(2j * g2 * h2)
    denominator = 1.0 + r12 * bottom + (r12 + bottom) * np.exp(2j * g1 * h1)
    ice_leg = 1j / g1 * np.exp(1j * g1 * (h1 - h)) * (1.0 - np.exp(2j * g1 * h))
    water_leg = np.exp(1j * g2 * zeta) + r23 * np.exp(1j * g2 * (2.0 * h2 - zeta))
    return ice_leg * (1.0 + r12) * water_leg / denominator


def two_layer_kernel(medium, omega, k, source_depth_m, receiver_depth_m):
    """Farmer and Xie's g(k): ice over a water half-space (no seafloor).

    Standing-wave form, from g = A sin γ₁z above the source, the ice's
    interface condition below it and a downgoing wave e^{iγ₂ζ} in the water:

        g = 2 sin(γ₁h) e^{iγ₂ζ} / (γ₁ cos γ₁H₁ − iδ₁γ₂ sin γ₁H₁),  δ₁ = ρ₁/ρ₂.

    Same parameters as :func:`three_layer_kernel`; ``medium.seafloor`` is ignored.
    """
    k1 = omega / medium.ice.speed_m_s
    k2 = omega / medium.water.speed_m_s
    g1, g2 = vertical_wavenumber(k1, k), vertical_wavenumber(k2, k)
    delta1 = medium.ice.density_kg_m3 / medium.water.density_kg_m3
    h1 = medium.ice.thickness_m
    zeta = receiver_depth_m - h1
    return (2.0 * np.sin(g1 * source_depth_m) * np.exp(1j * g2 * zeta)
            / (g1 * np.cos(g1 * h1) - 1j * delta1 * g2 * np.sin(g1 * h1)))


def _contour(k_max, depth, panel_width):
    """Gauss–Legendre nodes and weights on 0 → ε(1 − i) → k_max − iε."""
    corner = depth * (1.0 - 1.0j)
    legs = [(0.0, corner, _CORNER_PANELS), (corner, k_max - 1j * depth,
                               max(1, int(np.ceil((k_max - depth) / panel_width))))]
    nodes, weights = [], []
    for start, end, panels in legs:
        edges = start + (end - start) * np.linspace(0.0, 1.0, panels + 1)
        half = 0.5 * (edges[1:] - edges[:-1])
        mid = 0.5 * (edges[1:] + edges[:-1])
        nodes.append((mid[:, None] + half[:, None] * _GL_X).ravel())
        weights.append((half[:, None] * _GL_W).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


class _WavenumberIntegral:
    """∫ g(k) J0(kr) k dk on the contour, the kernel g computed once.

    The contour and its nodes depend only on the frequencies, the depths and
    the largest range, so a whole run's ranges share one kernel evaluation;
    each call then costs one Bessel table and one matrix product.
    """

    def __init__(self, kernel, medium, omega, source_depth_m, receiver_depth_m,
                 max_range_m):
        r_max = max(float(max_range_m), 1e-3)
        depth = min(_CONTOUR_GROWTH / r_max, _MAX_CONTOUR_DEPTH)
        panel = _PERIODS_PER_PANEL * min(2.0 * np.pi / r_max, depth)
        separation = receiver_depth_m - source_depth_m
        slowest = min(medium.ice.speed_m_s, medium.water.speed_m_s,
                      medium.seafloor.speed_m_s)
        k_limit = 1.1 * np.abs(omega) / slowest + _EVANESCENT_DECADES / separation
        self.max_range_m = r_max
        self.n_freq = omega.size
        self.nodes, weights = _contour(float(k_limit.max()), depth, panel)
        # Frequencies in blocks, each integrated only as far as it needs.
        self.blocks = []
        order = np.argsort(omega.real)
        for block in np.array_split(order, max(1, omega.size // 64)):
            n = int(np.searchsorted(self.nodes.real, k_limit[block].max()))
            g = kernel(medium, omega[block, None], self.nodes[None, :n],
                       source_depth_m, receiver_depth_m)
            self.blocks.append((block, g * (weights[:n] * self.nodes[:n])))
        self._grid = None

    def check_ranges(self, range_m):
        if range_m.size and range_m.max() > self.max_range_m * (1 + 1e-12):
            raise ValueError(f"range {range_m.max()} m is beyond the {self.max_range_m} m "
                             "this transfer function was built for")

    def __call__(self, range_m):
        self.check_ranges(range_m)
        return self._sum(range_m)

    def _sum(self, range_m):
        bessel = special.jv(0, self.nodes[:, None] * range_m[None, :])
        field = np.empty((self.n_freq, range_m.size), dtype=complex)
        for block, weighted in self.blocks:
            field[block] = weighted @ bessel[:weighted.shape[1]]
        return field

    def range_grid(self):
        """The :class:`_RangeGrid` of this integral (its tables made on first use)."""
        if self._grid is None:
            self._grid = _RangeGrid(self)
        return self._grid


class _RangeGrid:
    """The wavenumber integral on a uniform range grid, interpolated in range.

    Cheaper than the direct sum when many more ranges are asked for than the
    grid has points (many jumps, many hydrophones). For one block of
    frequencies the integral runs over k ≤ k_b, and J₀(kr) has its spectrum
    in r on |s| ≤ k, so G(ω, ·) is band-limited to k_b: each block gets a grid
    at ``_GRID_OVERSAMPLING`` times the Nyquist density π/k_b (a whole
    multiple of the finest spacing, so that all blocks share one Bessel
    table) and ``_STENCIL``-point Lagrange interpolation. G is even in r,
    which gives the stencils their points below r = 0. Measured: 2e-10 of the
    largest |G| at each frequency (tests/acoustics/test_green.py checks 1e-8).
    The grid runs a few stencils past the largest range; there the contour's
    e^{εr} growth exceeds its budget by well under a decade.
    """

    def __init__(self, integral):
        self.integral = integral
        bands = np.array([integral.nodes[weighted.shape[1] - 1].real
                          for _, weighted in integral.blocks])
        self.spacing_m = np.pi / (_GRID_OVERSAMPLING * bands.max())
        self.strides = np.maximum(1, np.floor(bands.max() / bands).astype(int))
        # Columns each stride needs to interpolate up to the largest range.
        self.columns = {int(s): int(integral.max_range_m / (s * self.spacing_m))
                        + _STENCIL // 2 + 2 for s in np.unique(self.strides)}
        self.points = max(s * (n - 1) for s, n in self.columns.items()) + 1
        self._groups = None

    def tables(self):
        """The grid's tables, made on first use: (stride, frequencies, table)."""
        if self._groups is None:
            nodes = self.integral.nodes
            bessel = special.jv(0, nodes[:, None] * (self.spacing_m * np.arange(self.points)))
            self._groups = []
            for s, n in self.columns.items():
                blocks = [self.integral.blocks[b] for b in np.flatnonzero(self.strides == s)]
                table = np.concatenate([weighted @ bessel[:weighted.shape[1], ::s][:, :n]
                                        for _, weighted in blocks])
                freqs = np.concatenate([f for f, _ in blocks])
                if np.array_equal(freqs, np.arange(freqs[0], freqs[0] + freqs.size)):
                    freqs = slice(freqs[0], freqs[0] + freqs.size)  # the usual case, faster
                # Stored (grid point, frequency): interpolation then reads rows.
                self._groups.append((s, freqs, np.ascontiguousarray(table.T)))
        return self._groups

    def __call__(self, range_m):
        self.integral.check_ranges(range_m)
        # In range order, neighbours share table rows while they are in cache;
        # filled range by range (rows), returned as the (frequency, range) view.
        order = np.argsort(range_m)
        field = np.empty((range_m.size, self.integral.n_freq), dtype=complex)
        for stride, freqs, table in self.tables():
            weights = _lagrange_matrix(range_m[order] / (stride * self.spacing_m),
                                       table.shape[0])
            field[order, freqs] = weights @ table
        return field.T


def _lagrange_matrix(position, columns):
    """Sparse (len(position) × columns) matrix of ``_STENCIL``-point Lagrange
    weights on a uniform grid, ``position`` in grid units (≥ 0); points below
    0 fold onto their mirror images (an even function)."""
    first = np.floor(position).astype(int) - _STENCIL // 2 + 1
    offset = position - first  # in [STENCIL/2 − 1, STENCIL/2)
    points = np.arange(_STENCIL)
    weights = np.ones((position.size, _STENCIL))
    for j in points:
        for m in points[points != j]:
            weights[:, j] *= (offset - m) / (j - m)
    rows = np.repeat(np.arange(position.size), _STENCIL)
    cols = np.abs(first[:, None] + points[None, :]).ravel()
    return sparse.csr_matrix((weights.ravel(), (rows, cols)),
                             shape=(position.size, columns))


def direct_ray_parameter(medium, range_m, source_depth_m, receiver_depth_m):
    """Horizontal slowness p, s/m, of the straight-through ice-and-water ray.

    Solves r = p(H₁ − h)/√(1/α₁² − p²) + pζ/√(1/α₂² − p²) (Snell's law; the
    paper's stationary point k₀ = k₁ cos θ₁ = k₂ cos θ₂ is k₀ = ωp).
    """
    a1, a2 = medium.ice.speed_m_s, medium.water.speed_m_s
    d1 = medium.ice_bottom_m - source_depth_m
    d2 = receiver_depth_m - medium.ice_bottom_m
    p_hi = np.full(np.shape(range_m), 1.0 / max(a1, a2))
    p_lo = np.zeros_like(p_hi)
    for _ in range(80):  # bisection: the offset is monotonic in p
        p = 0.5 * (p_lo + p_hi)
        offset = p * d1 / np.sqrt(a1 ** -2 - p ** 2) + p * d2 / np.sqrt(a2 ** -2 - p ** 2)
        too_far = offset > range_m
        p_hi = np.where(too_far, p, p_hi)
        p_lo = np.where(too_far, p_lo, p)
    return 0.5 * (p_lo + p_hi)


def _stationary_phase(medium, omega, range_m, source_depth_m, receiver_depth_m):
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
    """The unit-monopole field at one receiver depth, for many ranges.

    Built once per run (for the exact models this evaluates the wavenumber
    kernel at every frequency), then called with arrays of ranges.

    Parameters
    ----------
    medium : Medium
    freq_hz : 1-D array_like
        Frequencies, Hz (> 0).
    source_depth_m : float
        Source depth, inside the ice, m.
    receiver_depth_m : float
        Receiver depth, in the water, m.
    model : {"exact", "asymptotic", "two-layer"}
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
        medium.check_source_depth(source_depth_m)
        medium.check_receiver_depth(receiver_depth_m)
        self.medium, self.freq_hz, self.model = medium, freq_hz, model
        self.omega = 2.0 * np.pi * freq_hz + 1j * damping_per_s
        self.source_depth_m, self.receiver_depth_m = source_depth_m, receiver_depth_m
        if model == "asymptotic":
            self._integral = None
        else:
            kernel = three_layer_kernel if model == "exact" else two_layer_kernel
            self._integral = _WavenumberIntegral(kernel, medium, self.omega, source_depth_m,
                                                 receiver_depth_m, max_range_m)

    def for_ranges(self, count):
        """This field as a callable for ``count`` ranges in all (many calls).

        Itself (the direct sum: one Bessel table per range), or, when its
        range grid has fewer points than ``count``, the grid's interpolation
        (:class:`_RangeGrid`, 2e-10 of the direct sum), its table made now.
        """
        if self._integral is None:
            return self
        grid = self._integral.range_grid()
        if grid.points >= count:
            return self
        grid.tables()
        return grid

    def __call__(self, range_m):
        """G on the grid (freq_hz × range_m), 1/m, shape (n_freq, n_range)."""
        range_m = np.atleast_1d(np.asarray(range_m, dtype=float))
        if range_m.ndim != 1 or not np.all(np.isfinite(range_m) & (range_m > 0)):
            raise ValueError("range_m must be a 1-D array of positive, finite ranges")
        if self._integral is None:
            return _stationary_phase(self.medium, self.omega, range_m,
                                     self.source_depth_m, self.receiver_depth_m)
        return self._integral(range_m)


def field_table(medium, freq_hz, range_m, source_depth_m, receiver_depth_m, model="exact"):
    """Unit-monopole field on the outer grid of frequencies and ranges.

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
    """Complex pressure of a unit monopole in the ice at a receiver in the water.

    Parameters
    ----------
    medium : Medium
    freq_hz : array_like
        Frequencies, Hz (> 0).
    range_m : array_like
        Horizontal distances, m (> 0); broadcast against ``freq_hz``.
    source_depth_m : float
        Source depth in the ice, m, measured down from the top of the ice.
    receiver_depth_m : float
        Receiver depth in the water, m.
    model : {"exact", "asymptotic", "two-layer"}
        See the module docstring.

    Returns
    -------
    ndarray, complex
        The field, normalised so that an unbounded medium would give
        exp(ikR)/R (1/m), time dependence exp(−iωt); shape of the broadcast.
    """
    freq_hz, range_m = np.broadcast_arrays(np.asarray(freq_hz, dtype=float),
                                           np.asarray(range_m, dtype=float))
    freqs, fi = np.unique(freq_hz, return_inverse=True)
    ranges, ri = np.unique(range_m, return_inverse=True)
    table = field_table(medium, freqs, ranges, source_depth_m, receiver_depth_m, model)
    return table[fi.reshape(freq_hz.shape), ri.reshape(range_m.shape)]
