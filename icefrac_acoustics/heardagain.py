"""Seafloor paths told from crack jumps: a jump heard again.

In the water a jump is heard first along the grazing paths under the ice,
then again along the paths that have been down to the seafloor
(:func:`.traveltime.water_leg_times`: 35–45 ms and more later in 30 m of
water, and at tens of metres louder than the first arrival). A locator that
took those for jumps would double the catalogue; :class:`HeardAgain` tells
them apart, by timing and by how loud the medium's own field lets them be
(:func:`seafloor_path_excess_db`), for step 4 of :mod:`.locate`.
"""
import functools

import numpy as np
from scipy import signal, stats

from .detect import Picker, short_term_average
from .source import CrackSource
from .synthesis import synthesize
from .traveltime import ArraySeafloorPaths, first_arrival, water_leg_times


@functools.lru_cache(maxsize=64)
def seafloor_path_excess_db(medium, receiver_depths_m, ranges_m, orders, fs_hz,
                            picker=Picker(), source_depth_m=None, jump_length_m=0.55,
                            source=CrackSource()):
    """How much louder than the first arrival of the same jump each pair of
    its seafloor paths is heard, dB, in the medium's own field.

    Jumps of ``jump_length_m`` (m), from ``source``, at each range in
    ``ranges_m`` (m, a tuple) from hydrophones at ``receiver_depths_m`` (m,
    a tuple), their normals at 0, 45 and 90° to the line, are synthesised
    (:func:`.synthesis.synthesize`, one wavenumber integral for all depths)
    and each arrival's level is measured as the picker measures a pick's:
    the peak STA in the 2·sta_s after it, in the picker's band. A pair's
    level is the louder of its two paths; the result, the largest over the
    three directions, is an array (depths, orders, ranges), dB. Kept for the
    next call with the same arguments.

    The field's own, because it differs from one stack to another by more
    than a pick's level can tell: 5–8 m deep and 10–30 m off, the seafloor
    paths of a jump in elastic ice are 3–12 dB weaker against its first
    arrival than in fluid ice (the plate sends less into steep paths), the
    water's depth sets the paths, and a longer jump, lower in frequency, is
    heard first in a weaker lateral wave.
    """
    depths, ranges = np.asarray(receiver_depths_m, float), np.asarray(ranges_m, float)
    first = np.array([first_arrival(medium, ranges, d, source_depth_m)[0] for d in depths])
    paths = np.array([water_leg_times(medium, ranges, d, orders, source_depth_m)
                      for d in depths])                                  # (D, 2K, R)
    spacing = float(paths.max()) + 0.05
    angle, r = (a.ravel() for a in np.meshgrid(np.deg2rad([0.0, 45.0, 90.0]), ranges,
                                               indexing="ij"))
    n = r.size
    events = {"t_s": 0.02 + spacing * np.arange(n), "iter": np.zeros(n), "id1": np.zeros(n),
              "id2": np.ones(n), "x_m": r, "y_m": np.zeros(n),
              "length_m": np.full(n, jump_length_m), "nx": np.cos(angle), "ny": np.sin(angle),
              "opening_m": np.full(n, 1e-4 * jump_length_m), "energy_j": np.ones(n)}
    xyz = np.column_stack([np.zeros(depths.size), np.zeros(depths.size), depths])
    record = synthesize(events, medium, xyz, fs_hz=fs_hz, source=source,
                        source_depth_m=source_depth_m, window_s=spacing, progress=False)
    sos = picker.band(fs_hz)
    window = np.arange(2 * picker.windows(fs_hz)[0] + 1)
    t0 = events["t_s"].reshape(-1, ranges.size)                         # (directions, R)
    excess = np.empty((depths.size, orders, ranges.size))
    for d in range(depths.size):
        sta = short_term_average(signal.sosfilt(sos, record.channels[d]), fs_hz, picker.sta_s)

        def peak(t_s):
            at = np.round(np.asarray(t_s) * fs_hz).astype(int)[..., None] + window
            return sta[np.clip(at, 0, sta.size - 1)].max(axis=-1)

        ratio = peak(t0[None] + paths[d][:, None, :]) / peak(t0 + first[d])[None]
        excess[d] = 10 * np.log10(np.maximum(ratio, 1e-30)).reshape(
            orders, -1, ranges.size).max(axis=1)
    return excess


def inside_ellipse(dx_m, dy_m, covariance, n_sigma, grown_m=0.0):
    """Whether offsets (dx, dy) (m, arrays) lie inside the ``n_sigma`` error
    ellipse of a position's 2 × 2 ``covariance`` (m²), grown by ``grown_m``
    (m, per offset): (dx, dy) (C + (g/n)² I)⁻¹ (dx, dy)ᵀ ≤ n², so that it is
    a circle of radius g where C = 0 and the ellipse itself where g = 0."""
    extra = (np.asarray(grown_m, dtype=float) / n_sigma) ** 2
    a, b, c = covariance[0, 0] + extra, covariance[0, 1], covariance[1, 1] + extra
    return c * dx_m ** 2 - 2 * b * dx_m * dy_m + a * dy_m ** 2 <= n_sigma ** 2 * (a * c - b * b)


class HeardAgain:
    """Seafloor paths, recognised as the jumps that made them heard again.

    A group of picks is heard again when a source at some grid node, at one
    origin time, sent them along one seafloor path k
    (:func:`.traveltime.water_leg_times`): their times less the path-k
    travel times from the node agree within the χ² test at ``confidence``
    (each pick's standard error and ``multiple_sigma_s`` in quadrature), and
    that source was heard first: its first arrivals, from the same node at
    the same origin time, fall on all channels but one on a pick already
    taken (left out, or in a located jump, of whose burst the source could
    be), or where the record was loud (the STA the picker's ``noise_db``
    above the noise) from a source that could be of a located jump's burst,
    where the onsets of the burst's jumps are lost in its sound. A source
    could be of a located jump's burst within ``burst_s`` of its origin and
    inside its ``n_sigma`` error ellipse grown by how far the crack runs in
    between (``crack_speed_m_s``). (Loud sound alone is no evidence: after
    a burst the record is loud for tens of milliseconds, and any node would
    do. A located jump's pick is its first arrival, and evidence of no
    source elsewhere: on a line of hydrophones, where a location is poor
    across the line, some node far off it would fit.) A lone pick is heard
    again on the same terms. Loudness tells apart what timing cannot (a
    symmetric array hears a jump near its middle with the same delays
    between its hydrophones as that jump's seafloor paths): the n-th pair of
    paths (n = 0, 1, 2) is at most :func:`seafloor_path_excess_db` (in the
    medium's own field, for the record's jumps, at each hydrophone's depth)
    plus ``excess_margin_db`` louder than the first arrival heard on the same
    channel (a pick's ``snr_db``): in 30 m of water the first pair, steep and
    off the seafloor once, is some 25 dB weaker at 2 m and up to a few dB
    louder at 40 m; each further pair some 15 dB weaker. The bound is read
    at the node's ranges, or, for a source of a located jump's burst, at
    that jump's, where it was placed.

    A group can also be seafloor paths on some channels only, joined with a
    later jump's first arrivals on the others: :meth:`echoes` finds the picks
    that a located jump's own seafloor paths, predicted from where and when
    it was located, explain on two channels or more.

    Timing and loudness cannot always tell a jump from an earlier jump's
    seafloor paths (on a line of hydrophones some node fits any four
    picks); what follows can: :meth:`own_paths_heard` says whether a
    candidate's own seafloor paths, predicted from where and when it
    locates, were picked on as many channels as a source heard before needs.
    """

    def __init__(self, medium, xyz, grid, model, locator, source_depth_m, picks, sigma, picker,
                 jump):
        self.grid, self.model, self.picks, self.sigma = grid, model, picks, sigma
        self.multiple_sigma = locator.multiple_sigma_s
        self.burst_s, self.confidence = locator.burst_s, locator.confidence
        self.evidence = xyz.shape[0] - 1
        self.loud_db = picker.noise_db
        self.n_sigma = locator.n_sigma
        r = np.hypot(grid.x_m[None, :] - xyz[:, :1], grid.y_m[None, :] - xyz[:, 1:2])
        self.range_m = r
        # To the next 10 m: arrays that reach as far share their bounds.
        self.bound_ranges_m = tuple(np.r_[0.5, 2.0, 5.0, np.arange(10.0, 10.0 * np.ceil(
            r.max() / 10.0) + 1.0, 5.0)])
        depths, at_depth = np.unique(xyz[:, 2], return_inverse=True)
        self.excess = seafloor_path_excess_db(
            medium, tuple(depths.tolist()), self.bound_ranges_m, locator.multiple_orders,
            picks.fs_hz, picker, source_depth_m, *jump)[at_depth] + locator.excess_margin_db
        self.orders = locator.multiple_orders
        self.path_times = ArraySeafloorPaths(medium, xyz, model.max_range_m, self.orders,
                                             source_depth_m)
        self.paths = self.path_times(grid.x_m, grid.y_m)  # (C, 2·orders, G)
        self.span = float(self.paths.max() + locator.burst_s)
        self.crack_speed_m_s = jump[1].crack_speed_m_s
        self.xyz = xyz
        self.located = []  # (t0, x, y, covariance of x and y) of each located jump
        self.jump_of = np.full(len(picks), -1)  # the located jump each pick is in
        self.predicted = []  # each located jump's seafloor paths: see echoes

    def add(self, t0, first_s, group, x_m, y_m, covariance):
        """A located jump: origin time (s), first-arrival travel times to each
        channel (s), its picks, position (m), covariance of (x, y, t₀)."""
        self.jump_of[group] = len(self.located)
        self.located.append((t0, x_m, y_m, covariance[:2, :2]))
        self.predicted.append(self._own_paths(t0, first_s, group, x_m, y_m, covariance))

    def _in_burst(self, jump, origin_s, nodes):
        """Whether a source at ``nodes`` (grid indices) at ``origin_s`` (s,
        one per node) could be of a located jump's burst: within ``burst_s``
        of its origin, and inside its ``n_sigma`` error ellipse grown by how
        far the crack runs in between (``crack_speed_m_s``) and half a grid
        cell."""
        t0, x, y, covariance = self.located[jump]
        gap = np.abs(origin_s - t0)
        return (gap <= self.burst_s) & inside_ellipse(
            self.grid.x_m[nodes] - x, self.grid.y_m[nodes] - y, covariance, self.n_sigma,
            self.crack_speed_m_s * gap + self.grid.half_diagonal_m)

    def _own_paths(self, t0, first_s, group, x_m, y_m, covariance):
        """A jump's seafloor paths predicted from where and when it is
        located: their times (C, 2·orders) (s), those times' variances (the
        location's covariance carried through the paths' gradients, s²), and
        how loud each pair may be heard (C, orders), dB over the noise: the
        jump's first arrival on the channel plus the field's bound and
        ``excess_margin_db`` (see :meth:`echoes`)."""
        paths, slopes = self.path_times(x_m, y_m, gradient=True)
        gradient = np.concatenate([slopes, np.ones(paths.shape + (1,))], axis=-1)
        variance = np.einsum("ckx,xy,cky->ck", gradient, covariance, gradient)
        # How loud its first arrival was on each channel: its pick's SNR,
        # else the record's level where it came.
        picks = self.picks
        level = picks.level_after(np.arange(first_s.size), t0 + first_s).astype(float)
        level[picks.channel[group]] = picks.snr_db[group]
        r = np.hypot(x_m - self.xyz[:, 0], y_m - self.xyz[:, 1])
        bound = np.array([[np.interp(r[j], self.bound_ranges_m, self.excess[j, n])
                           for n in range(self.orders)] for j in range(r.size)])
        return t0 + paths, variance, level[:, None] + bound

    def _misfits(self, predicted, candidates):
        """How far each of ``candidates`` (pick indices) lies from each pair
        of the predicted seafloor paths (:meth:`_own_paths`), in standard
        errors (the pick's and the prediction's in quadrature; the nearer
        path of the pair), infinite where it is louder than the pair may be;
        (m, orders)."""
        arrival, variance, loudest = predicted
        picks = self.picks
        t, c, snr = (picks.time_s[candidates], picks.channel[candidates],
                     picks.snr_db[candidates])
        misfit = np.abs(t[:, None] - arrival[c]) / np.sqrt(
            self.sigma[candidates, None] ** 2 + variance[c])                   # (m, 2K)
        misfit[snr[:, None] > np.repeat(loudest[c], 2, axis=1)] = np.inf
        return misfit.reshape(misfit.shape[0], self.orders, 2).min(axis=2)

    def own_paths_heard(self, group, x_m, y_m, t0, covariance, free):
        """Whether a candidate jump, located at (x, y) (m) at ``t0`` (s) from
        the picks ``group``, was heard again: one pair of its own seafloor
        paths picked (among the ``free`` picks, a boolean mask) on as many
        channels as :meth:`explains` asks of a source heard before (all but
        one). A group of picks that fits both a jump and the seafloor paths
        of something earlier is the jump when its own paths were heard."""
        first_s = self.model(x_m, y_m)
        predicted = self._own_paths(t0, first_s, group, x_m, y_m, covariance)
        arrival = predicted[0]
        t = self.picks.time_s
        candidates = np.flatnonzero(free & (t >= arrival.min() - self.span)
                                    & (t <= arrival.max() + self.span))
        if candidates.size == 0:
            return False
        misfit = self._misfits(predicted, candidates)
        # A pick that a located jump's own seafloor paths explain as well is
        # no evidence of another's.
        for earlier in self.predicted:
            if earlier[0].max() + self.burst_s >= t[candidates].min():
                misfit[self._misfits(earlier, candidates).min(axis=1)
                       <= misfit.min(axis=1)] = np.inf
        c = self.picks.channel[candidates]
        return any(np.unique(c[misfit[:, n] <= self.n_sigma]).size >= self.evidence
                   for n in range(self.orders))

    def echoes(self, group):
        """The picks of ``group`` that are a located jump's seafloor paths.

        A pick on channel j is the n-th pair's path of a located jump when it
        lies within ``n_sigma`` of that path's time predicted from where and
        when the jump was located (the pick's standard error and the
        location's covariance carried through the path's gradient in
        quadrature), and is no louder against the jump's first arrival on j
        than :func:`seafloor_path_excess_db` plus ``excess_margin_db`` lets
        it be: the jump differs in length and direction from the one the
        bound is made with, the picks' levels are read in noise, and the
        paths of a burst's jumps are heard on top of one another. The timing
        does not allow for a burst, as :meth:`explains` does
        (``multiple_sigma_s``): these are the located jump's own paths. Picks
        so explained on two channels or more, by one jump and one pair, are
        its seafloor paths (on one, such a window can hold any pick of the
        burst's sound), whatever the group's other picks are: returned as
        indices into the picks, none if no jump explains two.
        """
        group = np.asarray(group)
        t, c = self.picks.time_s[group], self.picks.channel[group]
        out = np.zeros(group.size, dtype=bool)
        for predicted in self.predicted:
            arrival = predicted[0]
            if t.max() < arrival.min() - self.burst_s or t.min() > arrival.max() + self.burst_s:
                continue
            on = self._misfits(predicted, group) <= self.n_sigma
            for n in range(self.orders):
                if np.unique(c[on[:, n]]).size >= 2:
                    out |= on[:, n]
        return group[out]

    def explains(self, group, taken):
        """Whether ``group`` (pick indices) was heard before; ``taken`` marks
        the picks that were first arrivals of something."""
        picks, group = self.picks, np.asarray(group)
        t, c = picks.time_s[group], picks.channel[group]
        earlier = np.flatnonzero(taken & (picks.time_s < t.min())
                                 & (picks.time_s > t.min() - self.span))
        recent = [k for k, row in enumerate(self.located) if t.min() - row[0] < self.span]
        if earlier.size == 0 and not recent:
            return False
        weight = 1.0 / (picks.sigma_s[group] ** 2 + self.multiple_sigma ** 2)
        limit = stats.chi2.ppf(self.confidence, group.size - 1) if group.size > 1 else 0.0
        for n in range(self.paths.shape[1] // 2):
            # Each pick on either path of the n-th pair (on some hydrophones
            # the one, on others the other may be picked).
            up, down = t[:, None] - self.paths[c, 2 * n], t[:, None] - self.paths[c, 2 * n + 1]
            best_chi2, best_mean = np.full(up.shape[1], np.inf), None
            for start in (up, down):
                mean = weight @ start / weight.sum()
                for _ in range(2):
                    origin = np.where(np.abs(up - mean) <= np.abs(down - mean), up, down)
                    mean = weight @ origin / weight.sum()
                chi2 = weight @ (origin - mean) ** 2
                best_mean = mean if best_mean is None else np.where(chi2 < best_chi2, mean,
                                                                    best_mean)
                best_chi2 = np.minimum(chi2, best_chi2)
            mean = best_mean
            nodes = np.flatnonzero(best_chi2 <= limit)
            if nodes.size == 0:
                continue
            arrival = mean[nodes] + self.grid.times_s[:, nodes]        # (C, nodes)
            slowness = np.linalg.norm(self.grid.slowness_s_m[:, nodes], axis=-1)
            half_cell = self.grid.half_diagonal_m
            heard = np.zeros(arrival.shape, dtype=bool)
            louder = np.zeros(nodes.size, dtype=bool)
            jumps = set(recent) | set(self.jump_of[earlier][self.jump_of[earlier] >= 0].tolist())
            in_burst = {k: self._in_burst(k, mean[nodes], nodes) for k in jumps}
            near = np.zeros(nodes.size, dtype=bool)
            # How far each node's seafloor paths ran, for the loudness bound:
            # from the earliest located jump whose burst it could be of, as
            # that jump was placed (across a line of hydrophones a node may
            # lie metres off it, where the bound is several dB looser).
            range_m = self.range_m[:, nodes].copy()
            placed = np.zeros(nodes.size, dtype=bool)
            for k in sorted(jumps):
                if k in recent:
                    near |= in_burst[k]
                _, x, y, _ = self.located[k]
                mine = in_burst[k] & ~placed
                range_m[:, mine] = np.hypot(x - self.xyz[:, :1], y - self.xyz[:, 1:2])
                placed |= mine
            for j in range(arrival.shape[0]):
                # What was heard when this source's first arrival came: a
                # pick, or loud sound (another jump's, or seafloor paths) in
                # which it may be lost; not quiet.
                level = picks.level_after(j, arrival[j]).astype(float)
                mine = earlier[picks.channel[earlier] == j]
                if mine.size:
                    gap = np.abs(picks.time_s[mine][:, None] - arrival[j][None, :])
                    tolerance = (self.n_sigma * np.hypot(self.sigma[mine],
                                                         self.multiple_sigma)[:, None]
                                 + half_cell * slowness[j][None, :])
                    hit = gap <= tolerance
                    of = self.jump_of[mine]
                    for i in np.flatnonzero(of >= 0):
                        hit[i] &= in_burst[of[i]]
                    heard[j] = hit.any(axis=0)
                    level = np.maximum(level, np.where(hit, picks.snr_db[mine][:, None],
                                                       -np.inf).max(axis=0))
                heard[j] |= (level >= self.loud_db) & near
                if np.any(c == j):
                    louder |= (picks.snr_db[group][c == j].max() - level
                               > np.interp(range_m[j], self.bound_ranges_m,
                                           self.excess[j, n]))
            if np.any((heard.sum(axis=0) >= self.evidence) & ~louder):
                return True
        return False
