"""Picks grouped by the sources that could explain them: a grid search over (x, y, t₀).

For a trial source at grid node g, a pick s on channel c fixes the origin
time t₀ = t_s − T_c(g); every other channel j then expects an arrival at
t₀ + T_j(g), and its pick nearest that time is explained when it lies within

    k √(σ_s² + σ_j²) + (Δ/√2) |∇T_j(g) − ∇T_c(g)|,

k standard errors of the two picks plus what the difference of the two
travel times can change within half a grid cell's diagonal (Δ the grid's
step; the gradients are the rays' horizontal slownesses). Each pick of a
time window is tried as such a seed at every node; the node that explains
the most channels, and among those the smallest χ² of the explained
differences, is the seed's best source. This is REAL's counting of picks a
candidate explains (Zhang, Ellsworth and Beroza 2019, Seismol. Res. Lett.
90, 2276–2284), with every pick as a seed instead of the first P pick of a
station: the array's shape does not enter, only the travel times from each
node to each hydrophone. Nothing here depends on the order picks come in,
so one jump's picks are not split over several detections when the array
is wide or one-sided.
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class SourceGrid:
    """Trial positions and their travel times to every hydrophone.

    Attributes
    ----------
    x_m, y_m : ndarray, (G,)
        Node positions, m.
    times_s : ndarray, (C, G)
        First-arrival time from each node to each channel, s.
    slowness_s_m : ndarray, (C, G, 2)
        Its gradient in (x, y), s/m.
    step_m : float
        Node spacing, m.
    slowness_difference_s_m : ndarray, (C, C, G)
        |∇T_j − ∇T_c| at each node, s/m.
    """

    x_m: np.ndarray
    y_m: np.ndarray
    times_s: np.ndarray
    slowness_s_m: np.ndarray
    step_m: float
    slowness_difference_s_m: np.ndarray = None

    def __post_init__(self):
        if self.slowness_difference_s_m is None:
            self.slowness_difference_s_m = np.linalg.norm(
                self.slowness_s_m[:, None] - self.slowness_s_m[None, :], axis=-1)

    @classmethod
    def over(cls, region, step_m, model):
        """Nodes every ``step_m`` over ``region`` = (x_lo, x_hi, y_lo, y_hi), m;
        ``model(x, y, gradient=True)`` (a :class:`.traveltime.ArrayTravelTimes`) gives (C, G) times and (C, G, 2)
        slownesses."""
        x_lo, x_hi, y_lo, y_hi = region
        gx, gy = np.meshgrid(np.arange(x_lo, x_hi + 1e-9, step_m),
                             np.arange(y_lo, y_hi + 1e-9, step_m))
        gx, gy = gx.ravel(), gy.ravel()
        times, slowness = model(gx, gy, gradient=True)
        return cls(gx, gy, times, slowness, float(step_m))

    @property
    def half_diagonal_m(self):
        """Half a cell's diagonal, m: how far a source may lie from its nearest node."""
        return self.step_m / np.sqrt(2.0)

    @property
    def spread_s(self):
        """The largest difference of arrival times across the array for a
        source anywhere on the grid, s: all first arrivals of one jump fall
        within it."""
        return float((self.times_s.max(axis=0) - self.times_s.min(axis=0)).max())


def best_sources(seeds, channel, time_s, sigma_s, available, grid, n_sigma):
    """Each seed's best node and the picks it explains.

    Parameters
    ----------
    seeds : ndarray of int
        Indices of the picks to try as seeds.
    channel, time_s, sigma_s : ndarray
        Every pick's channel, time (s) and standard error (s).
    available : ndarray of int
        Indices of the picks that may be explained (the seeds among them).
    grid : SourceGrid
    n_sigma : float
        k above.

    Returns
    -------
    count : ndarray of int, (S,)
        Channels explained at each seed's best node (the seed's own included).
    chi2 : ndarray, (S,)
        Σ (difference / its standard error)² over the explained picks.
    node : ndarray of int, (S,)
    members : list of ndarrays of int
        The explained picks of each seed, the seed first.
    origin_s : ndarray, (S,)
        The origin time the seed gives at its best node, s.
    """
    seeds = np.asarray(seeds, dtype=int)
    n_channels = grid.times_s.shape[0]
    cs = channel[seeds]
    t0 = time_s[seeds, None] - grid.times_s[cs]                 # (S, G)
    count = np.ones(t0.shape, dtype=int)
    chi2 = np.zeros(t0.shape)
    chosen = np.full((n_channels,) + t0.shape, -1)
    half_diagonal = grid.half_diagonal_m
    for j in range(n_channels):
        pool = available[channel[available] == j]
        if pool.size == 0:
            continue
        pool = pool[np.argsort(time_s[pool], kind="stable")]
        tj = time_s[pool]
        expected = t0 + grid.times_s[j]
        k = np.searchsorted(tj, expected)
        below, above = np.clip(k - 1, 0, pool.size - 1), np.clip(k, 0, pool.size - 1)
        nearer = np.where(np.abs(tj[above] - expected) < np.abs(tj[below] - expected),
                          above, below)
        pick = pool[nearer]
        residual = time_s[pick] - expected
        pair_sigma = np.hypot(sigma_s[pick], sigma_s[seeds, None])
        geometry = half_diagonal * grid.slowness_difference_s_m[j, cs]
        explained = (np.abs(residual) <= n_sigma * pair_sigma + geometry) & (cs[:, None] != j)
        count += explained
        chi2 += np.where(explained, (residual / pair_sigma) ** 2, 0.0)
        chosen[j] = np.where(explained, pick, -1)
    # Most channels first, then the smallest χ² (below n_sigma² per pick).
    score = count * (n_sigma ** 2 * n_channels + 1.0) - chi2
    node = np.argmax(score, axis=1)
    rows = np.arange(seeds.size)
    members = []
    for s, g in zip(rows, node):
        picked = chosen[:, s, g]
        members.append(np.concatenate([[seeds[s]], picked[picked >= 0]]))
    return count[rows, node], chi2[rows, node], node, members, t0[rows, node]
