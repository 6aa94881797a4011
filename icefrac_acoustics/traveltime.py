"""When a crack jump's sound first reaches a hydrophone: travel times in the stack.

A source in the ice at depth h, a receiver in the water at depth z, range r.
A ray that leaves the source with horizontal slowness p crosses the ice below
the source, H₁ − h, and the water above the receiver, ζ = z − H₁, bending at
the ice–water interface by Snell's law (the same p in both layers):

    X(p) = p (H₁ − h)/η₁ + p ζ/η₂,         η_j = √(1/α_j² − p²),
    T(p) = p X + (H₁ − h) η₁ + ζ η₂.

The ray that reaches range r has X(p*) = r (X grows from 0 to ∞ as p runs
from 0 to 1/α₁, so p* is unique; :func:`.green.direct_ray_parameter`), and
T(r) = T(p*), with dT/dr = p*. Since the ice is faster than the water, the
ray runs through the ice ever closer to horizontal as r grows, and enters the
water ever closer to the critical angle θc = arcsin(α₂/α₁); beyond a few
metres

    T(r) → r/α₁ + ζ √(1/α₂² − 1/α₁²),

the lateral wave: it runs along the ice at the ice's speed and leaks into the
water at θc (at 10 m from a source at mid-ice, 5 m deep, the two differ by
0.02 ms). The straight line through the water, √(r² + ζ²)/α₂, comes much
later (1.7 ms at 10 m, 8 ms at 30 m); a straight line at the ice's speed
would come too early. Nothing arrives before T(r): written as a sum over
slownesses (the wavenumber integral of :mod:`.green`, k = ωp), the direct
path's integrand is real for every real p below p*, since ice and water are
layers of finite thickness (no branch point there) and the seafloor's branch
point 1/α₃ lies above 1/α₁ > p*; so the signal starts at T(p*) (the
Cagniard–de Hoop argument). The onsets of the exact synthetic field follow
T(r) within 0.07 ms (under three samples at 40 kHz) from 1 to 30 m, 5 and
15 m deep (``tests/acoustics/test_traveltime.py``). A crack through the
elastic plate is a line of such sources, h from 0 to H₁; its sound comes
first from its lower end, h = H₁ (:func:`first_sound_depth`), and the
exact elastic field's onset follows that ray within three samples 15 and
25 m deep.

Sound that has been down to the seafloor and back arrives later along the
same kind of ray, with a longer water leg: W = ζ + 2m H₂ (down, up to the ice
and down again, m times) or W = 2H₂ − ζ + 2m H₂ (off the seafloor once more
than off the ice), m = 0, 1, …; :func:`water_leg_times` gives them (the
picker hears them as further arrivals, 35–45 ms later in 30 m of water).
"""
import numpy as np
from scipy import interpolate

from .green import direct_ray_parameter


def first_sound_depth(medium, source_depth_m=None):
    """Depth in the ice, m, from which a jump's first sound leaves.

    ``source_depth_m`` when given (a point source there); else the
    synthesis's own source: in the paper's fluid ice a point at
    mid-thickness, in the elastic ice a crack through the whole plate
    (:mod:`.plate`), whose lower end, at the ice's bottom, is nearest the
    water. Its sound reaches a hydrophone first from there, before that of
    its mid-depth by (H₁/2)η₁: 0.32 ms straight down through 1.75 m of ice,
    nothing towards the lateral wave (η₁ → 0).
    """
    if source_depth_m is not None:
        medium.check_source_depth(float(source_depth_m))
        return float(source_depth_m)
    return medium.ice_bottom_m if medium.elastic else medium.ice.thickness_m / 2.0


def _ray_time(medium, range_m, source_depth_m, water_leg_m):
    ice_leg = medium.ice_bottom_m - source_depth_m
    p = direct_ray_parameter(medium, range_m, source_depth_m,
                             medium.ice_bottom_m + water_leg_m)
    eta1 = np.sqrt(np.maximum(medium.ice.speed_m_s ** -2 - p ** 2, 0.0))
    eta2 = np.sqrt(medium.water.speed_m_s ** -2 - p ** 2)
    return p * range_m + ice_leg * eta1 + water_leg_m * eta2, p


def first_arrival(medium, range_m, receiver_depth_m, source_depth_m=None):
    """Travel time of the first arrival and its slope in range.

    Parameters
    ----------
    medium : Medium
    range_m : array_like
        Horizontal range from source to receiver, m (≥ 0).
    receiver_depth_m : float or array_like
        Receiver depth, in the water, m (broadcast against ``range_m``).
    source_depth_m : float or None
        Source depth in the ice, m; None: the synthesis's source
        (:func:`first_sound_depth`).

    Returns
    -------
    time_s : ndarray
        T(r), s.
    slowness_s_m : ndarray
        dT/dr = p*, s/m (the ray's horizontal slowness).
    """
    h = first_sound_depth(medium, source_depth_m)
    depth = np.asarray(receiver_depth_m, dtype=float)
    for z in np.unique(depth):
        medium.check_receiver_depth(float(z))
    range_m, depth = np.broadcast_arrays(np.asarray(range_m, dtype=float), depth)
    return _ray_time(medium, range_m, h, depth - medium.ice_bottom_m)


def water_leg_times(medium, range_m, receiver_depth_m, orders=2, source_depth_m=None):
    """Arrival times of the paths that have crossed the water more than once, s.

    Returns an array of shape (2·orders,) + broadcast shape: for m = 0 …
    orders − 1, the paths with water legs 2H₂ − ζ + 2mH₂ (one more reflection
    off the seafloor than off the ice) and ζ + 2(m + 1)H₂, in that order.
    """
    return _water_legs(medium, range_m, receiver_depth_m, orders, source_depth_m)[0]


def _water_legs(medium, range_m, receiver_depth_m, orders, source_depth_m):
    """:func:`water_leg_times` and their slopes in range, s and s/m."""
    h = first_sound_depth(medium, source_depth_m)
    range_m, depth = np.broadcast_arrays(np.asarray(range_m, dtype=float),
                                         np.asarray(receiver_depth_m, dtype=float))
    zeta, h2 = depth - medium.ice_bottom_m, medium.water.thickness_m
    legs = []
    for m in range(orders):
        legs += [2 * h2 - zeta + 2 * m * h2, zeta + 2 * (m + 1) * h2]
    times, slowness = zip(*(_ray_time(medium, range_m, h, leg) for leg in legs))
    return np.array(times), np.array(slowness)


class TravelTimeTable:
    """T(r) and dT/dr of :func:`first_arrival` at one receiver depth, for
    many calls: a cubic Hermite spline through the exact values and slopes
    every ``spacing_m`` (error below 1e-9 s at 0.05 m), continued linearly
    past ``max_range_m``.
    """

    def __init__(self, medium, receiver_depth_m, max_range_m, source_depth_m=None,
                 spacing_m=0.05):
        ranges = np.arange(0.0, max_range_m + 2 * spacing_m, spacing_m)
        time, slowness = first_arrival(medium, ranges, receiver_depth_m, source_depth_m)
        self.max_range_m = float(ranges[-1])
        self._end = (float(time[-1]), float(slowness[-1]))
        self._spline = interpolate.CubicHermiteSpline(ranges, time, slowness)
        self._slope = self._spline.derivative()

    def __call__(self, range_m):
        """(T, dT/dr) at ``range_m``, s and s/m."""
        r = np.asarray(range_m, dtype=float)
        inside = np.minimum(r, self.max_range_m)
        past = np.maximum(r - self.max_range_m, 0.0)
        return (self._spline(inside) + self._end[1] * past,
                np.where(past > 0, self._end[1], self._slope(inside)))


class ArrayTravelTimes:
    """First-arrival times from points of the floe's plane to each hydrophone
    of an array, and their gradients, for many calls: for each hydrophone
    depth, :func:`first_arrival` every ``spacing_m`` in range, and a cubic
    Hermite interpolation through those values and slopes (as
    :class:`TravelTimeTable`, error below 1e-9 s at 0.05 m), evaluated for all
    hydrophones in one pass; continued linearly past ``max_range_m``.

    Parameters
    ----------
    medium : Medium
    xyz : (C, 3) array_like
        Hydrophone positions, m.
    max_range_m : float
        Largest horizontal range tabulated, m.
    source_depth_m : float or None
        Source depth in the ice, m; None: the synthesis's source
        (:func:`first_sound_depth`).
    """

    def __init__(self, medium, xyz, max_range_m, source_depth_m=None, spacing_m=0.05):
        self.xyz = np.asarray(xyz, dtype=float)
        self.spacing_m = float(spacing_m)
        ranges = np.arange(0.0, max_range_m + 2 * spacing_m, spacing_m)
        depths, which = np.unique(self.xyz[:, 2], return_inverse=True)
        tables = [self._tabulate(medium, ranges, depth, source_depth_m) for depth in depths]
        self._time = np.array([tables[k][0] for k in which])       # (C, paths, N)
        self._slowness = np.array([tables[k][1] for k in which])
        self.max_range_m = float(ranges[-1])

    @staticmethod
    def _tabulate(medium, ranges, depth, source_depth_m):
        """Times and slopes at ``ranges`` of each path tabulated, (paths, N)."""
        time, slowness = first_arrival(medium, ranges, depth, source_depth_m)
        return time[None], slowness[None]

    def _evaluate(self, x_m, y_m, channels, gradient):
        """Times (channels, paths, *shape of x, y) and their gradients."""
        channels = np.arange(self.xyz.shape[0]) if channels is None else np.asarray(channels)
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        extra = (slice(None),) + (None,) * x.ndim
        dx = x[None] - self.xyz[channels, 0][extra]
        dy = y[None] - self.xyz[channels, 1][extra]
        r = np.hypot(dx, dy)
        inside = np.minimum(r, self.max_range_m - 1e-9)
        position = inside / self.spacing_m
        i = position.astype(int)
        u = position - i
        # (channels, paths, *shape)
        row = (channels[extra] * np.ones(i.shape, dtype=int))[:, None]
        path = np.arange(self._time.shape[1])[(None, slice(None)) + (None,) * x.ndim]
        i, u, r, inside = i[:, None], u[:, None], r[:, None], inside[:, None]
        dx, dy = dx[:, None], dy[:, None]
        t0, t1 = self._time[row, path, i], self._time[row, path, i + 1]
        p0, p1 = self._slowness[row, path, i], self._slowness[row, path, i + 1]
        h = self.spacing_m
        u2, u3 = u * u, u * u * u
        time = ((2 * u3 - 3 * u2 + 1) * t0 + (u3 - 2 * u2 + u) * h * p0
                + (-2 * u3 + 3 * u2) * t1 + (u3 - u2) * h * p1)
        past = r - inside
        time = time + past * p1
        if not gradient:
            return time
        slope = ((6 * u2 - 6 * u) / h * (t0 - t1) + (3 * u2 - 4 * u + 1) * p0
                 + (3 * u2 - 2 * u) * p1)
        slope = np.where(past > 0, p1, slope)
        r = np.maximum(r, 1e-9)
        return time, np.stack([slope * dx / r, slope * dy / r], axis=-1)

    def __call__(self, x_m, y_m, channels=None, gradient=False):
        """Times (channels, *shape of x, y), s, and with ``gradient`` their
        gradient in (x, y) (channels, *shape, 2), s/m."""
        out = self._evaluate(x_m, y_m, channels, gradient)
        return (out[0][:, 0], out[1][:, 0]) if gradient else out[:, 0]


class ArraySeafloorPaths(ArrayTravelTimes):
    """The times of the seafloor paths (:func:`water_leg_times`, ``orders``
    pairs) from points of the floe's plane to each hydrophone, and their
    gradients, tabulated and interpolated as :class:`ArrayTravelTimes`."""

    def __init__(self, medium, xyz, max_range_m, orders, source_depth_m=None, spacing_m=0.05):
        self.orders = int(orders)
        super().__init__(medium, xyz, max_range_m, source_depth_m, spacing_m)

    def _tabulate(self, medium, ranges, depth, source_depth_m):
        return _water_legs(medium, ranges, depth, self.orders, source_depth_m)

    def __call__(self, x_m, y_m, channels=None, gradient=False):
        """Times (channels, 2·orders, *shape of x, y), s, and with ``gradient``
        their gradient in (x, y) (channels, 2·orders, *shape, 2), s/m."""
        return self._evaluate(x_m, y_m, channels, gradient)
