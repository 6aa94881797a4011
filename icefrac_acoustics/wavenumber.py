"""Wavenumber integrals of the stack, for many receiver depths, ranges and azimuthal orders.

A source in the ice radiates into the water a field that, for each azimuthal
order m it radiates (0 for a monopole; 0 and 2 for a vertical tensile crack),
is

    G_m(ω, r, z) = ∫ g_m(ω, k, z) J_m(kr) k dk,   g_m = C_m(ω, k) W(ω, k, z),

where C_m depends only on the frequency and the horizontal wavenumber (the
down-going wave's amplitude at the top of the water) and, with
ζ = z − H₁ the depth below the ice,

    W = e^{iγ₂ζ} + r₂₃ e^{iγ₂(2H₂ − ζ)}

is the water column's own depth dependence (down-going wave and its seabed
reflection, r₂₃ the seabed's pressure reflection coefficient). So one
evaluation of C_m per frequency serves every receiver depth, and one table of
J_m(kr) per range grid serves every depth and hydrophone.

The integral runs along a contour below the real k axis: with exp(−iωt) the
trapped modes' poles sit on or just above the axis, and a path k = u − iε
keeps every pole and branch point at least ε away. J_m on that path grows like
e^{εr}; ε is chosen for the largest range so that this growth stays within a
set budget of digits.
"""
import numpy as np
from scipy import sparse

from .bessel import bessel_table, bessel_tables
from .resources import available_memory_bytes

# Gauss–Legendre panels of 32 nodes, each spanning at most ten periods of
# J_m(k r_max) and at most 5.7 contour depths (a pole ε off the path then lies
# outside the panel's Bernstein ellipse of ρ ≈ 1.4, ρ^{-64} ≈ 1e-10); the leg
# from k = 0 down to the contour gets six panels where the stack's branch
# points ω/c lie near it (at ω → iσ they sit σ/c above k = 0), one where they
# lie beyond twice its reach (see WavenumberIntegral). Measured on the default
# stack against 32-node panels of one period on a contour three times
# shallower: 2e-10 of the largest |G| at each frequency, 1e-8 at worst of |G|,
# with 45 % of the nodes that 16-node panels of two periods (and a growth of
# e^{6.9}) need for 2e-9.
_NODES_PER_PANEL = 32
_PERIODS_PER_PANEL = 10.0
_DEPTHS_PER_PANEL = 5.7
_CORNER_PANELS = 6
# A block of frequencies takes the one-panel corner where ω/c_max, c_max the
# stack's fastest speed, is at least this many times the corner's reach: its
# branch points and trapped modes then lie outside the panel's Bernstein
# ellipse of ρ ≈ 5.8 (ρ^{-64} ≈ 1e-49), and a plate's complex modes, kept
# 0.3 rad/m from the leg (plate.plate_contour_depth), outside ρ ≈ 3.9.
# Measured on the default stacks, fluid and elastic, sources in the ice and
# the water, windows' damping 8 to 67/s, reaches 3 to 100 m, against a corner
# of twelve panels: the same error, to two digits; one panel at every
# frequency loses three digits at 0 Hz.
_FAR_SINGULARITY = 2.0
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_NODES_PER_PANEL)
# J_m on the contour grows like exp(ε r); allowing exp(11) = 6e4 costs 4.8 of
# the sixteen digits of double precision.
_CONTOUR_GROWTH = 11.0
_MAX_CONTOUR_DEPTH = 2.0  # rad/m
# Beyond the largest wavenumber that propagates anywhere the integrand decays
# like exp(−√(k² − k_p²) (z − h)); integrating until that is exp(−36) leaves
# it, times J_m's growth e^{εr} ≤ e^{11}, at e^{−25} (1e-11).
_EVANESCENT_EXPONENT = 36.0
_BLOCK = 64  # frequencies integrated together, each block only as far as it needs
# Range grid (see RangeGrid): twice the Nyquist density, 24-point stencils,
# spacings whole multiples of half the finest block's.
_GRID_OVERSAMPLING = 2.0
_STENCIL = 24
_STRIDE_STEPS = 2
# Π_{m≠j} (j − m) of the barycentric Lagrange weights (in floating point: 23! overflows int64).
_STENCIL_DENOMINATORS = np.array([np.prod([float(j - m) for m in range(_STENCIL) if m != j])
                                  for j in range(_STENCIL)])


def vertical_wavenumber(kj, k):
    """γ = √(kj² − k²) on the branch Im γ ≥ 0 (outgoing or decaying)."""
    gamma = np.sqrt(np.asarray(kj, dtype=complex) ** 2 - np.asarray(k, dtype=complex) ** 2)
    return np.where(gamma.imag < 0, -gamma, gamma)


def water_waves(medium, omega, k):
    """γ₂ of the water and b = r₂₃ e^{2iγ₂H₂}, the seabed's reflection
    referred to the top of the water (see the module docstring)."""
    rho2, rho3 = medium.water.density_kg_m3, medium.seafloor.density_kg_m3
    g2 = vertical_wavenumber(omega / medium.water.speed_m_s, k)
    g3 = vertical_wavenumber(medium.seafloor.wavenumber(omega), k)
    r23 = (rho3 * g2 - rho2 * g3) / (rho3 * g2 + rho2 * g3)
    return g2, r23 * np.exp(2j * medium.water.thickness_m * g2)


def depth_factor(medium, g2, bottom, receiver_depth_m):
    """W = e^{iγ₂ζ} + r₂₃ e^{iγ₂(2H₂ − ζ)} = e^{iγ₂ζ} + b / e^{iγ₂ζ} at the
    receiver's depth. e^{iγ₂ζ} = e^{−ζ Im γ₂} (cos + i sin)(ζ Re γ₂) and its
    inverse from one real exponential, one cosine and one sine (numpy's
    vectorised real functions: a quarter less time than its complex
    exponential and a complex division, the same to 1e-15). Where e^{−ζ Im γ₂}
    underflows (to 0 or to a subnormal, whose inverse overflows), b is smaller
    still (ζ < 2H₂ − ζ) and the seabed's term is dropped."""
    zeta = receiver_depth_m - medium.ice_bottom_m
    phase = zeta * g2.real
    decay = np.exp(-zeta * g2.imag)
    cos, sin = np.cos(phase), np.sin(phase)
    with np.errstate(over="ignore", divide="ignore"):
        grow = 1.0 / decay
    w = np.empty(np.shape(g2), dtype=complex)
    w.real, w.imag = cos, -sin
    w *= grow
    w *= bottom
    lost = ~np.isfinite(grow)
    if lost.any():
        w[lost] = 0.0
    w.real += decay * cos
    w.imag += decay * sin
    return w


def _limit(reach, tail):
    """Where to stop: beyond the largest wavenumber that propagates, ``reach``,
    waves decay at least like exp(−√(k² − reach²) d) over the separation d,
    which is exp(−_EVANESCENT_EXPONENT) at √(reach² + tail²), tail = exponent / d."""
    return float(np.hypot(reach, tail))


def _gauss(start, end, panels):
    """Gauss–Legendre nodes and weights on ``panels`` equal panels of start → end."""
    edges = start + (end - start) * np.linspace(0.0, 1.0, panels + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    return (mid[:, None] + half[:, None] * _GL_X).ravel(), (half[:, None] * _GL_W).ravel()


def _contour(k_max, depth, periods_width, shallow=None):
    """The contour 0 → ε(1 − i) → k_max − iε, panels at most ``periods_width``
    and ``_DEPTHS_PER_PANEL`` depths wide; or, with ``shallow`` = (ε_s, K_s):
    within ε_s of the axis up to Re k = K_s, 0 → ε_s(2 − i) → K_s − iε_s, then
    down at 45° to the depth ε (if deeper) and on to k_max. The shallow
    corner is the gentler: at the zero frequency (ω = iσ) a plate's flexural
    pole lies on a ray some 38° below the axis (45° for a free plate, less
    under the water's load), which a 45° corner passes below.

    Returns the first leg's end, the leg (from k = 0) twice, as (nodes,
    weights) of ``_CORNER_PANELS`` panels and of one, and the rest as
    (nodes, weights)."""
    if shallow is None:
        near, corner = depth, depth * (1.0 - 1.0j)
    else:
        near = min(shallow[0], depth)
        corner = near * (2.0 - 1.0j)
    legs = []
    if near < depth and k_max > max(shallow[1], 2.0 * near) + depth - near:
        turn = max(shallow[1], 2.0 * near) - 1j * near
        bottom = turn + (depth - near) * (1.0 - 1.0j)
        near_width = min(periods_width, _DEPTHS_PER_PANEL * near)
        legs += [(corner, turn, near_width), (turn, bottom, near_width)]
        start = bottom
    else:  # no room to go deeper before the end
        depth, start = near, corner
    legs.append((start, k_max - 1j * depth, min(periods_width, _DEPTHS_PER_PANEL * depth)))
    rest = [_gauss(a, b, max(1, int(np.ceil(abs(b - a) / width)))) for a, b, width in legs]
    return (corner, _gauss(0.0, corner, _CORNER_PANELS), _gauss(0.0, corner, 1),
            tuple(np.concatenate(part) for part in zip(*rest)))


class WavenumberIntegral:
    """The fields G_m of one source at several receiver depths, C_m computed once.

    Parameters
    ----------
    kernel
        The source in its stack: ``kernel.orders`` (the azimuthal orders m);
        ``kernel.water_waves(omega, k)``, a tuple of arrays of what the depth
        factor needs (for a source in the ice γ₂ and b, :func:`water_waves`),
        kept per block; ``kernel.coefficients(omega, k, waves)`` (C_m, shape
        (orders, *broadcast)); ``kernel.depth_factor(waves, depth)`` (W at a
        receiver depth, :func:`depth_factor` for a source in the ice);
        ``kernel.wavenumber_limit(omega)`` (rad/m, the wavenumber beyond which
        every wave decays on its way to the receiver), ``kernel.separation_m(depth)``
        (the vertical distance over which it decays, m), and, optionally,
        ``kernel.shallow_contour``: (ε_s, K_s), rad/m, how far below the real
        axis the contour may go for Re k up to K_s without passing poles that
        lie there (None: no such poles); ``kernel.medium``, whose fastest
        speed places the branch points nearest k = 0.
    omega : 1-D ndarray
        Angular frequencies, rad/s (complex: ω + iσ).
    receiver_depths_m : 1-D array_like
        The receiver depths it serves.
    max_range_m : float
        The largest range it will be asked for, m: it sets the contour.
    """

    def __init__(self, kernel, omega, receiver_depths_m, max_range_m):
        self.kernel, self.omega = kernel, omega
        self.depths_m = np.atleast_1d(np.asarray(receiver_depths_m, dtype=float))
        self.orders = tuple(kernel.orders)
        r_max = max(float(max_range_m), 1e-3)
        depth = min(_CONTOUR_GROWTH / r_max, _MAX_CONTOUR_DEPTH)
        periods = _PERIODS_PER_PANEL * 2.0 * np.pi / r_max
        self._tail = {float(d): _EVANESCENT_EXPONENT / kernel.separation_m(d)
                      for d in self.depths_m}
        propagating = kernel.wavenumber_limit(omega)
        self.max_range_m = r_max
        self.n_freq = omega.size
        corner, fine, coarse, main = _contour(
            _limit(propagating.max(), max(self._tail.values())), depth, periods,
            getattr(kernel, "shallow_contour", None))
        # self.nodes: the fine corner, the one-panel corner, the rest ("main")
        self.nodes, weights = (np.concatenate(part) for part in zip(fine, coarse, main))
        self._main = fine[0].size + coarse[0].size
        # C_m and the water's waves of every block, kept (at most, each block
        # reaching the last node)
        nearest = max(self._tail, key=self._tail.get)
        self.fits((len(self.orders) + 2) * 16 * omega.size * self.nodes.size, nearest,
                  "its kernel")
        corners = slice(0, fine[0].size), slice(fine[0].size, self._main)
        far = _FAR_SINGULARITY * abs(corner) * kernel.medium.max_speed_m_s
        # Per block: frequency indices, the largest propagating wavenumber,
        # C_m · weight · k and the water's waves on its corner's nodes and the
        # main nodes the shallowest depth needs, and its corner.
        self.blocks = []
        order = np.argsort(omega.real)
        for block in np.array_split(order, max(1, omega.size // _BLOCK)):
            reach = float(propagating[block].max())
            n = self._node_count(reach, max(self._tail.values()))
            own = corners[bool(omega[block].real.min() >= far)]
            rows = np.r_[own, self._main:self._main + n]
            w, k = omega[block, None], self.nodes[None, rows]
            waves = kernel.water_waves(w, k)
            c = kernel.coefficients(w, k, waves)
            c *= weights[rows] * self.nodes[rows]
            self.blocks.append((block, reach, c, waves, own))
        self._grid = None

    def fits(self, need_bytes, depth_m, what):
        """Refuse, naming the receiver depth, an integral whose ``what`` would
        take more memory than this machine has: a receiver close to the source
        hears evanescent waves to wavenumbers of 36/separation, and the
        integral's nodes and grid grow as its inverse."""
        have = available_memory_bytes()
        if need_bytes > have:
            k_max = self.nodes.real.max()
            raise ValueError(
                f"receiver_depth_m = {depth_m:g} m is {self.kernel.separation_m(depth_m):.3g} m "
                f"from the source's nearest point: the waves it hears decay so little on the "
                f"way that the wavenumber integral runs to {k_max:.0f} rad/m ({self.nodes.size} "
                f"nodes), and {what} would take about {need_bytes / 2 ** 30:.3g} GiB, more "
                f"than this machine's {have / 2 ** 30:.3g} GiB available; put the receiver "
                f"farther from the source (in elastic ice the crack reaches the ice's bottom)")

    def _node_count(self, reach, tail):
        return int(np.searchsorted(self.nodes[self._main:].real, _limit(reach, tail)))

    def node_count(self, block, depth_m):
        """How many of the main nodes (beyond the corner) a block needs at one
        receiver depth."""
        _, reach, c, _, corner = self.blocks[block]
        return min(c.shape[-1] - (corner.stop - corner.start),
                   self._node_count(reach, self._tail[float(depth_m)]))

    def band(self, block, depth_m):
        """The largest wavenumber (real part) a block reaches at one depth, rad/m."""
        return self.nodes[self._main + self.node_count(block, depth_m) - 1].real

    def rows(self, block, depth_m):
        """A block's nodes at one receiver depth as two slices of ``nodes``:
        its corner and its main nodes; :meth:`weighted`'s columns in that order."""
        corner = self.blocks[block][4]
        return corner, slice(self._main, self._main + self.node_count(block, depth_m))

    def weighted(self, block, depth_m):
        """C_m W k dk on one block's nodes at one receiver depth, (orders, freqs, nodes)."""
        _, _, c, waves, corner = self.blocks[block]
        n = corner.stop - corner.start + self.node_count(block, depth_m)
        return c[..., :n] * self.kernel.depth_factor(tuple(w[:, :n] for w in waves), depth_m)

    def check_ranges(self, range_m):
        if range_m.size and range_m.max() > self.max_range_m * (1 + 1e-12):
            raise ValueError(f"range {range_m.max()} m is beyond the {self.max_range_m} m "
                             "this field was built for")

    def direct(self, depth_m, range_m):
        """G_m summed at each range: (orders, n_freq, n_range), 1/m."""
        self.check_ranges(range_m)
        n_max = max(self.node_count(b, depth_m) for b in range(len(self.blocks)))
        self.fits(16 * len(self.orders) * (self._main + n_max) * range_m.size, depth_m,
                  f"its Bessel table at {range_m.size} ranges")
        bessel = bessel_table(self.orders, self.nodes[:self._main + n_max], range_m)
        field = np.empty((len(self.orders), self.n_freq, range_m.size), dtype=complex)
        for b, (indices, *_) in enumerate(self.blocks):
            weighted = self.weighted(b, depth_m)
            corner, main = self.rows(b, depth_m)
            split = corner.stop - corner.start
            for i, table in enumerate(bessel):
                field[i, indices] = (weighted[i, :, :split] @ table[corner]
                                     + weighted[i, :, split:] @ table[main])
        return field

    def range_grid(self):
        """The :class:`RangeGrid` of this integral (its tables made on first use)."""
        if self._grid is None:
            self._grid = RangeGrid(self)
        return self._grid


class RangeGrid:
    """The fields on a uniform range grid, interpolated in range.

    Cheaper than the direct sum when many more ranges are asked for than the
    grid has points (many jumps, many hydrophones). For one block of
    frequencies at one receiver depth the integral runs over k ≤ k_b, and
    J_m(kr) has its spectrum in r on |s| ≤ k, so G_m(ω, ·) is band-limited to
    k_b: each block gets a grid at ``_GRID_OVERSAMPLING`` times the Nyquist
    density π/k_b, each a whole multiple (its stride) of half the finest
    block's spacing, so that all blocks and all depths share one Bessel table
    per order: a block is sampled at most 3/2 times as densely as it needs
    where whole multiples of the finest spacing would give it up to twice
    (10 % of the range tables' products on the benchmark's arrays; a third of
    the finest spacing gains 4 % more, and for the elastic plate, whose field
    is strong up to the water's wavenumber, near its band, costs a factor 2.4
    in the record's error). ``_STENCIL``-point
    Lagrange interpolation. J_m is even in r for even m, which gives the
    stencils their points below r = 0. The band k_b hugs the integrand's own
    (see :func:`_limit`), so the grid has little slack: measured 1e-9 of the
    largest |G| at each frequency at 25 m depth, 3e-11 at 5 m, where 16
    points gave 3e-7 and 9e-9 (tests/acoustics/test_green.py checks 1e-8),
    for fluid ice; the elastic plate's field is strong up to the water's
    wavenumber, near the band's edge, and at 5 m the grid gives 4e-7 of it
    at the highest frequencies (order 2), 3e-10 of a record's peak.
    The grid runs a few stencils past the largest range; there the contour's
    e^{εr} growth exceeds its budget by well under a decade.
    """

    def __init__(self, integral):
        if any(m % 2 for m in integral.orders):
            raise ValueError("the range grid folds r < 0 onto r > 0: even orders only")
        self.integral = integral
        # bands[d, b]: the largest wavenumber of block b at depth d
        self.bands = np.array([[integral.band(b, d) for b in range(len(integral.blocks))]
                               for d in integral.depths_m])
        self.spacing_m = np.pi / (_GRID_OVERSAMPLING * _STRIDE_STEPS * self.bands.max())
        self.strides = np.maximum(_STRIDE_STEPS, np.floor(
            _STRIDE_STEPS * self.bands.max() / self.bands).astype(int))
        # Columns each stride needs to interpolate up to the largest range.
        self.columns = {int(s): int(integral.max_range_m / (s * self.spacing_m))
                        + _STENCIL // 2 + 2 for s in np.unique(self.strides)}
        # the ranges some stride samples, in units of the spacing
        self._used = {s: s * np.arange(n) for s, n in self.columns.items()}
        self._ranges = np.unique(np.concatenate(list(self._used.values())))
        # the grid's extent in the densest block's spacing: what it costs
        # against a direct sum at as many ranges
        self.points = max(s * (n - 1) for s, n in self.columns.items()) // _STRIDE_STEPS + 1
        self._bessel = None
        self._tables, self._packed = {}, {}

    def _bessel_tables(self):
        """J_m(k r_j) for each stride: {stride: (3, orders, nodes, columns)},
        real part, imaginary part and their sum, on both corners and the main
        nodes that stride's blocks need."""
        if self._bessel is None:
            integral = self.integral
            depths = range(integral.depths_m.size)
            need = {s: max(integral.node_count(b, integral.depths_m[d])
                           for d in depths for b in range(len(integral.blocks))
                           if self.strides[d, b] == s) for s in self.columns}
            used, points = self._used, self._ranges
            main = integral._main
            strides = list(self.columns)
            parts = [(main + need[s], np.searchsorted(points, used[s])) for s in strides]
            nearest = integral.depths_m[np.argmax(self.bands.max(axis=1))]
            integral.fits(24 * len(integral.orders) * sum(n * c.size for n, c in parts),
                          nearest, f"its range grid's Bessel tables ({points.size} ranges)")
            # each stride's table, the values strides share computed once, as
            # gauss_product takes them
            tables = bessel_tables(integral.orders, integral.nodes[:main + max(need.values())],
                                   self.spacing_m * points, parts, gauss=True)
            self._bessel = dict(zip(strides, tables))
        return self._bessel

    def tables(self, depth_m, span_m=None):
        """The grid's tables at one receiver depth, made on first use:
        [(stride, frequencies, table of shape (orders × columns, freqs), the
        table's first column)], for ranges in ``span_m`` = (lowest, highest),
        m (None: all up to the largest; a table per depth over only the
        ranges its hydrophones hear costs only what they need).
        Interpolate at grid position r/(stride · spacing) − first column."""
        key = self._key(depth_m, span_m)
        if key not in self._tables:
            _, low, high = key
            integral, bessel = self.integral, self._bessel_tables()
            strides = self.strides[np.flatnonzero(integral.depths_m == key[0])[0]]
            orders = len(integral.orders)
            layout = []
            for s in np.unique(strides):
                # the stencils of every range in the span (see lagrange_weights)
                spacing = s * self.spacing_m
                first = max(0, int(np.floor(low / spacing)) - _STENCIL // 2 + 1)
                last = min(self.columns[int(s)], int(np.floor(high / spacing)) + _STENCIL // 2 + 1)
                members = np.flatnonzero(strides == s)
                freqs = np.concatenate([integral.blocks[b][0] for b in members])
                layout.append((s, first, last, members, freqs))
            # the tables end to end in one buffer, as windows.pair_records reads them
            sizes = [orders * (last - first) * freqs.size for _, first, last, _, freqs in layout]
            starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
            buffer = np.empty(starts[-1], dtype=complex)
            groups = []
            for (s, first, last, members, freqs), at, size in zip(layout, starts, sizes):
                n = last - first
                table = buffer[at:at + size].reshape(orders, n, freqs.size)
                col = 0
                for b in members:
                    weighted = integral.weighted(b, depth_m)
                    corner, main = integral.rows(b, depth_m)
                    width, split = weighted.shape[1], corner.stop - corner.start
                    for i in range(orders):
                        j = bessel[int(s)][:, i, :, first:last]
                        into = table[i, :, col:col + width]
                        if corner.stop == main.start:
                            # the one-panel corner lies just before the main
                            # nodes: one product (a second, of 32 nodes, and
                            # the sum of the two cost 10 % more)
                            gauss_product(j[:, corner.start:main.stop], weighted[i], into)
                        else:
                            gauss_product(j[:, corner], weighted[i, :, :split], into)
                            into += gauss_product(j[:, main], weighted[i, :, split:])
                    col += width
                if np.array_equal(freqs, np.arange(freqs[0], freqs[0] + freqs.size)):
                    freqs = slice(freqs[0], freqs[0] + freqs.size)  # the usual case, faster
                # Stored (order × grid point, frequency): interpolation then reads rows.
                groups.append((int(s), freqs, table.reshape(orders * n, -1), first))
            self._tables[key] = groups
            self._packed[key] = (buffer.view(np.float64), 2 * starts)
        return self._tables[key]

    def packed(self, depth_m, span_m=None):
        """The tables of :meth:`tables` as they lie in memory, end to end:
        (values, starts), table s's real and imaginary parts interleaved in
        values[starts[s]:starts[s + 1]] (as :func:`.windows.end_to_end` lays
        out arrays)."""
        self.tables(depth_m, span_m)
        return self._packed[self._key(depth_m, span_m)]

    def _key(self, depth_m, span_m):
        low, high = (0.0, self.integral.max_range_m) if span_m is None else span_m
        return float(depth_m), float(low), float(high)

    def __call__(self, depth_m, range_m, order_weights=None):
        """Σ_m w_m G_m at the ranges: (n_range, n_freq), 1/m.

        ``order_weights``: (orders, n_range), the azimuthal factor of each
        order at each range (default: 1 for every order).
        """
        self.integral.check_ranges(range_m)
        orders = len(self.integral.orders)
        if order_weights is None:
            order_weights = np.ones((orders, range_m.size))
        # In range order, neighbours share table rows while they are in cache.
        order = np.argsort(range_m)
        field = np.empty((range_m.size, self.integral.n_freq), dtype=complex)
        for stride, freqs, table, _ in self.tables(depth_m):
            weights = _lagrange_matrix(range_m[order] / (stride * self.spacing_m),
                                       table.shape[0] // orders, order_weights[:, order])
            field[order, freqs] = weights @ table
        return field


def gauss_product(j, w, out=None):
    """Jᵀ Wᵀ, complex (columns, frequencies), by Gauss's form of a complex
    matrix product: three real products where the complex one takes four
    (Higham 1992, SIAM J. Matrix Anal. Appl. 13, 681–687).

    ``j`` = (A, B, A + B), real (3, nodes, columns), J = A + iB; ``w``
    complex (frequencies, nodes); ``out`` complex (columns, frequencies) to
    write into (default: a new array). With X + iY = Jᵀ and U + iV = Wᵀ,
    P₁ = (X + Y)U, P₂ = X(V − U), P₃ = Y(U + V) and Jᵀ Wᵀ = P₁ − P₃ +
    i(P₁ + P₂). A range grid's Bessel table serves every block of
    frequencies at every depth, so its three parts are made once
    (:func:`.bessel.bessel_tables` with ``gauss``), W's per product. Each
    element's error is round-off of Σ|J||W| (Higham's bound, with |X| + |Y|
    and |U| + |V| in place of |X| and |U|).
    """
    u = np.ascontiguousarray(w.real)
    first = j[2].T @ u.T
    if out is None:
        out = np.empty(first.shape, dtype=complex)
    np.subtract(first, j[1].T @ (w.imag + u).T, out=out.real)
    np.add(first, j[0].T @ (w.imag - u).T, out=out.imag)
    return out


def lagrange_weights(position):
    """``_STENCIL``-point Lagrange weights on a uniform grid: (first point, weights)."""
    first = np.floor(position).astype(int) - _STENCIL // 2 + 1
    offset = position - first  # in [STENCIL/2 − 1, STENCIL/2)
    points = np.arange(_STENCIL)
    diff = offset[:, None] - points[None, :]
    on_node = diff == 0.0
    diff[on_node] = 1.0
    # barycentric form: w_j = Π_m (x − m) / ((x − j) Π_{m≠j} (j − m))
    weights = np.prod(diff, axis=1, keepdims=True) / (diff * _STENCIL_DENOMINATORS)
    hit = on_node.any(axis=1)
    weights[hit] = on_node[hit]
    return first, weights


def _lagrange_matrix(position, columns, order_weights):
    """Sparse (len(position) × orders·columns) matrix of Lagrange weights times
    each order's factor; ``position`` in grid units (≥ 0); points below 0 fold
    onto their mirror images (even functions)."""
    first, weights = lagrange_weights(position)
    orders = order_weights.shape[0]
    cols = np.abs(first[:, None] + np.arange(_STENCIL)[None, :])
    data = (order_weights[:, :, None] * weights[None]).transpose(1, 0, 2).ravel()
    cols = (cols[:, None, :] + columns * np.arange(orders)[None, :, None]).ravel()
    rows = np.repeat(np.arange(position.size), orders * _STENCIL)
    return sparse.csr_matrix((data, (rows, cols)), shape=(position.size, orders * columns))
