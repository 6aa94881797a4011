"""Crack jumps detected and located from a multichannel record.

1. Picks: onsets on every channel (:mod:`.detect`).
2. Association (:mod:`.associate`): the picks are grouped by the sources that
   could explain them. In a sliding window that starts at the earliest pick
   not yet used and spans the largest spread of arrival times across the
   array, every unused pick is tried as a seed at every node of a grid over
   the region; the seed whose best node explains the most channels (then the
   smallest χ²) gives the next candidate jump. A pick that no node explains
   together with ``min_channels`` − 1 others is left out, with that reason.
3. Location: least squares over (x, y, t₀) with the first-arrival times of
   the layered medium (:mod:`.traveltime`), each pick weighted by its
   standard error (the picker's and ``model_sigma_s`` in quadrature), from
   the candidate's node; then, at the solution, the pick of every channel
   nearest its predicted time is taken when it lies within ``n_sigma`` of it
   (the prediction's own error included), and the fit is made again, until
   the picks no longer change. A fit that fails the χ² test at ``confidence``
   drops its worst pick while it keeps ``min_channels``. Each pick explains
   at most one jump: the picks of a located jump are used up.
4. Heard again: a jump is heard again along the paths that have been down
   to the seafloor (:func:`.traveltime.water_leg_times`, 35–45 ms and more
   later in 30 m of water, at tens of metres louder than the grazing first
   arrival). A candidate whose picks fit such a path of a source heard
   before, and are no louder against its first arrivals than the field lets
   them be, is that source heard again (:class:`_HeardAgain`), and so is a
   lone pick that falls on one. Of such a candidate only the earliest pick
   is used up and the window tried again: a later jump's first arrivals on
   some channels can join seafloor paths on others in one candidate. The
   picks of a candidate that fall, on two channels or more, on a located
   jump's own seafloor paths predicted within their errors are used up as
   heard again, and the rest tried again. Either way, a candidate that
   locates and whose own seafloor paths follow, picked on all channels but
   one, is a jump (:meth:`_HeardAgain.own_paths_heard`): a jump can come
   where an earlier one's seafloor paths do, and on a line of hydrophones
   its picks then fit those paths at some node.
5. What is not located is said, not guessed. A candidate whose picks fit no
   single source at ``confidence`` (overlapping jumps), whose position
   falls outside the region, or whose standard error in x or y is wider
   than the region (three picks that no source fits exactly: the least
   squares stops where their travel times' gradients are nearly parallel,
   and its covariance says the jump could be anywhere) gives way to the
   window's next (another seed's
   group may hold the right pick where its own took a wrong one), up to
   ``candidates`` of them; when none locates, the earliest pick of the first
   is let go as unlocated, with that candidate's reason, and the window is
   tried again without it. Lone picks that no source explains on enough
   channels are gathered into detections (picks less than the array's
   spread apart) with their best count, and so are the picks let go.

6. Guided picks. A jump can rise above the noise on one channel too little
   to trigger there (the trigger wants ``Picker.noise_db``, 10 dB): where a
   location needs every hydrophone of the array (four), it would be left
   out. The picks that no source explained, or that were let go, are tried
   as seeds once more, among themselves; where all channels but one of
   them (at least three) fit a source inside the region, its least squares
   predicts the onset on the channel it misses, within ``n_sigma`` of the
   prediction's standard error (the fit's covariance carried through the
   travel times, and ``model_sigma_s``). Where that window is no wider
   than AIC's and holds no pick of the channel, the channel is picked there
   as a trigger is, without the trigger, to the lower
   ``Picker.guided_noise_db`` (:func:`.detect.pick_near`). With these picks
   the association is made again over the stretches of the record that
   hold one; a location needs its χ² test as before, the guided pick now
   one of its checks.

Which point of a jump is located: the point its first sound comes from. A
jump is a moving source, and its first sound leaves where it starts; the
synthetic source of :mod:`.source` starts it (α₁/c)·L/2 behind the link's
midpoint along the jump (:func:`.compare.error_to_first_sound`), and that is
what the locations are compared with.

The standard errors ``sx_m``, ``sy_m``, the covariance ``cov_xy_m2`` and the
origin time's standard error ``st0_s`` are those of the least squares, scaled
by χ²/dof when that exceeds one: the 95 % error ellipse is
(Δx, Δy) C⁻¹ (Δx, Δy)ᵀ ≤ χ²₂(0.95) = 5.99.
"""
from dataclasses import asdict, dataclass, field
import functools
import time

import numpy as np
from scipy import optimize, signal, stats

from .associate import SourceGrid, best_sources
from .detect import CATALOGUE_PICKER, Picker, pick_near, pick_record, short_term_average
from .hydrophones import check_in_water, hydrophone_array
from .progress import Progress
from .source import CrackSource
from .synthesis import synthesize
from .traveltime import (ArraySeafloorPaths, ArrayTravelTimes, first_arrival, first_sound_depth,
                         water_leg_times)

LOCATED_COLUMNS = ("t0_s", "x_m", "y_m", "sx_m", "sy_m", "cov_xy_m2", "st0_s", "channels",
                   "residual_s", "snr_db")
UNLOCATED_COLUMNS = ("t_first_s", "channels", "reason")
#: What became of a pick (``Location.pick_state``).
PICK_STATES = ("free", "in a located jump", "heard again", "explained by no source",
               "in an unlocated detection")
_FREE, _JUMP, _HEARD_AGAIN, _LONE, _UNLOCATED = range(5)
_GUIDED_SEEDS = 32  # seeds tried at once for guided picks


@dataclass(frozen=True)
class Locator:
    """Settings of association and location.

    Parameters
    ----------
    min_channels : int
        Picks a location needs; 4 leaves one to check the fit. With fewer
        hydrophones than this, all of them.
    model_sigma_s : float
        Travel-time error added in quadrature to each pick's, s: the model's
        onset against the exact field (up to 0.07 ms, :mod:`.traveltime`),
        the picker's bias on an emergent onset, and the spread of a
        metre-long jump's first sound over the directions it is heard in.
    position_sigma_m : float
        Standard error of each hydrophone's surveyed horizontal position, m
        (none for a synthetic record). It adds σ/α₁ to each pick's
        travel-time error, in quadrature: α₁ is the ice's speed, and a first
        arrival's time changes with range no faster than the lateral wave's
        1/α₁ (0.36 ms a metre in the default ice).
    n_sigma : float
        How many standard errors from its predicted time a pick may lie and
        still be explained by a source.
    confidence : float
        The χ² test's level: picks that fit worse than this are not one source.
    grid_step_m : float
        Spacing of the grid of trial positions, m.
    margin_m : float
        How far beyond the region (the floe, or the array) a jump may lie, m.
    multiple_sigma_s : float
        Standard error of a predicted seafloor path's time, s: the located
        position's, and a burst's spread about it.
    multiple_orders : int
        Pairs of seafloor paths predicted per located jump; 3 reach past
        0.1 s in 30 m of water, beyond which they are too weak to pick.
    burst_s : float
        How long after a located jump others from about where it was may
        follow unlocated, whose seafloor paths are recognised with its own, s.
    excess_margin_db : float
        Added to :func:`seafloor_path_excess_db`, dB: a burst's seafloor
        paths and its first arrivals are sums of its jumps' sound that
        interfere differently (two equal jumps can raise the one 6 dB against
        the other), jumps differ in length and direction from the one the
        bound is made with, and the picks' levels are read in noise.
    candidates : int
        How many candidates of a window (distinct groups of picks, most
        channels and earliest first) are tried before its earliest pick is
        let go as not located.
    guided : bool
        Where a location needs every hydrophone (four, or ``min_channels``
        of them), pick the channel that a source heard on all the others
        misses, where it predicts its onset, and associate again (step 6 of
        the module docstring).
    """

    min_channels: int = 4
    model_sigma_s: float = 1e-4
    position_sigma_m: float = 0.0
    n_sigma: float = 3.0
    confidence: float = 0.999
    grid_step_m: float = 0.5
    margin_m: float = 5.0
    multiple_sigma_s: float = 5e-4
    multiple_orders: int = 3
    burst_s: float = 0.01
    excess_margin_db: float = 8.0
    candidates: int = 4
    guided: bool = True

    def __post_init__(self):
        if int(self.min_channels) != self.min_channels or self.min_channels < 3:
            raise ValueError(f"Locator.min_channels must be a whole number >= 3, "
                             f"got {self.min_channels!r}")
        if not 0.5 < self.confidence < 1.0:
            raise ValueError(f"Locator.confidence must be in (0.5, 1), got {self.confidence!r}")
        for name in ("model_sigma_s", "n_sigma", "grid_step_m", "multiple_sigma_s",
                     "burst_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Locator.{name} must be positive, got {getattr(self, name)!r}")
        if not (np.isfinite(self.position_sigma_m) and self.position_sigma_m >= 0):
            raise ValueError(f"Locator.position_sigma_m must be zero or positive, got "
                             f"{self.position_sigma_m!r}")
        for name in ("multiple_orders", "candidates"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"Locator.{name} must be a whole number >= 1, got {value!r}")


@dataclass
class Location:
    """What :func:`locate` found.

    Attributes
    ----------
    located : dict of ndarrays
        One entry per located jump, in time order: the columns of
        :data:`LOCATED_COLUMNS`.
    members : list of ndarrays of int
        The picks (indices into ``picks``) of each located jump.
    unlocated : dict of lists
        Detections not located: :data:`UNLOCATED_COLUMNS`.
    picks : Picks
    meta : dict
        Settings, region, counts, timings.
    pick_state : ndarray of int
        What became of each pick: :data:`PICK_STATES` gives the names.
    """

    located: dict
    members: list
    unlocated: dict
    picks: object
    meta: dict = field(default_factory=dict)
    pick_state: np.ndarray = None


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


def check_array(record, medium):
    """The record's hydrophones as (N, 3), refused by name if they cannot
    locate anything: none in the record, fewer than 3, one out of the water."""
    if record.p_pa.ndim == 1:
        raise ValueError("the record has one channel; locating needs at least 3 "
                         "hydrophones")
    if record.hydrophones_xyz_m is None:
        raise ValueError("the record has no hydrophones_xyz_m: where its hydrophones were "
                         "is unknown")
    xyz, _ = hydrophone_array(record.hydrophones_xyz_m)
    channels = record.channels.shape[0]
    if xyz.shape[0] != channels:
        raise ValueError(f"hydrophones_xyz_m has {xyz.shape[0]} row(s), the record {channels} "
                         "channel(s): need one (x, y, z) per channel")
    if channels < 3:
        raise ValueError(f"the record has {channels} hydrophone(s); locating needs at "
                         "least 3")
    check_in_water(xyz, medium)
    return xyz


def locate(record, medium, region=None, picker=CATALOGUE_PICKER, locator=Locator(),
           source_depth_m=None, progress=True, jump_length_m=0.55, source=CrackSource()):
    """Detect and locate crack jumps in a multichannel record.

    Parameters
    ----------
    record : Record
        With ``hydrophones_xyz_m`` (at least 3, in the water).
    medium : Medium
        The stack the sound travelled through.
    region : (x_min, x_max, y_min, y_max) or None
        Where jumps can be, m (the floe); None: the array's bounding box.
        Extended by ``locator.margin_m``.
    picker : Picker
    locator : Locator
    source_depth_m : float or None
        Depth of the sources in the ice, m; None: the synthesis's own, whose
        first sound leaves from mid-thickness in the fluid ice and from the
        ice's bottom in the elastic (:func:`.traveltime.first_sound_depth`).
    progress : bool
        Show a progress bar on runs longer than two seconds.
    jump_length_m, source : float, CrackSource
        The jumps the record is taken to hold (as :class:`.sizes.SizeModel`
        takes them): how loud their seafloor paths are against their first
        arrivals (:func:`seafloor_path_excess_db`) is theirs.

    Returns
    -------
    Location
    """
    clock = time.perf_counter()
    xyz = check_array(record, medium)
    if region is None:
        region = (xyz[:, 0].min(), xyz[:, 0].max(), xyz[:, 1].min(), xyz[:, 1].max())
    m = locator.margin_m
    x_lo, x_hi, y_lo, y_hi = (float(v) + d for v, d in zip(region, (-m, m, -m, m)))
    corners = np.array([[x_lo, y_lo], [x_lo, y_hi], [x_hi, y_lo], [x_hi, y_hi]])
    reach = np.hypot(xyz[:, None, 0] - corners[None, :, 0],
                     xyz[:, None, 1] - corners[None, :, 1]).max()
    model = ArrayTravelTimes(medium, xyz, reach + 1.0, source_depth_m)
    grid = SourceGrid.over((x_lo, x_hi, y_lo, y_hi), locator.grid_step_m, model)
    spread = grid.spread_s
    setup_s = time.perf_counter() - clock

    clock = time.perf_counter()
    picks = pick_record(record, picker)
    pick_s = time.perf_counter() - clock

    clock = time.perf_counter()
    need = min(locator.min_channels, xyz.shape[0])
    bounds = (x_lo, x_hi, y_lo, y_hi)
    setting = (medium, xyz, grid, model, locator, need, bounds, source_depth_m, picker,
               (jump_length_m, source))
    *first, horizon = _associate(picks, *setting, progress)
    guided = _guided_picks(picks, first[0], *setting) if locator.guided else None
    if guided is not None:
        picks, first = _associate_again(picks, guided, first, horizon + 2 * grid.spread_s,
                                        setting, progress)
    state, found, members_of, unlocated = first
    order = np.argsort([row[0] for row in found], kind="stable")
    located = {name: np.array([found[i][k] for i in order],
                              dtype=int if name == "channels" else float)
               for k, name in enumerate(LOCATED_COLUMNS)}
    order_u = np.argsort(unlocated["t_first_s"], kind="stable")
    unlocated = {name: [values[i] for i in order_u] for name, values in unlocated.items()}
    meta = {
        "picker": asdict(picker), "locator": asdict(locator),
        "region_m": [x_lo, x_hi, y_lo, y_hi], "hydrophones_xyz_m": xyz.tolist(),
        "source_depth_m": first_sound_depth(medium, source_depth_m),
        "grid_nodes": int(grid.x_m.size), "arrival_spread_s": spread,
        "picks": len(picks),
        "picks_per_channel": np.bincount(picks.channel, minlength=xyz.shape[0]).tolist(),
        "picks_in_located_jumps": int(np.count_nonzero(state == _JUMP)),
        "guided_picks": int(np.count_nonzero(picks.guided)),
        "guided_picks_in_located_jumps": int(np.count_nonzero(picks.guided & (state == _JUMP))),
        "picks_heard_again": int(np.count_nonzero(state == _HEARD_AGAIN)),
        "picks_unexplained": int(np.count_nonzero(state == _LONE)),
        "picks_in_unlocated": int(np.count_nonzero(state == _UNLOCATED)),
        "noise_level_pa2": picks.noise_pa2.tolist(),
        "located": int(located["t0_s"].size), "unlocated": len(unlocated["reason"]),
        "timings_s": {"setup": setup_s, "picking": pick_s,
                      "association_and_location": time.perf_counter() - clock},
    }
    return Location(located=located, members=[members_of[i] for i in order],
                    unlocated=unlocated, picks=picks, meta=meta, pick_state=state)


def _model_variance(locator, medium):
    """What a travel time's variance holds beside its pick's: the model's and
    the hydrophones' survey's, s²."""
    return locator.model_sigma_s ** 2 + (locator.position_sigma_m / medium.ice.speed_m_s) ** 2


def _sigma(picks, locator, medium):
    """Each pick's travel-time standard error: the picker's, the model's and
    the hydrophones' survey's in quadrature, s."""
    return np.sqrt(picks.sigma_s ** 2 + _model_variance(locator, medium))


def _associate(picks, medium, xyz, grid, model, locator, need, bounds, source_depth_m, picker,
               jumps, progress, label="association"):
    """Steps 2–5 of the module docstring on ``picks``: each pick's state, the
    located jumps' rows, their picks, the unlocated detections, and how long
    after a pick the association may still read it (s: seafloor paths and
    bursts)."""
    x_lo, x_hi, y_lo, y_hi = bounds
    spread = grid.spread_s
    sigma = _sigma(picks, locator, medium)
    state = np.full(len(picks), _FREE)
    lone_best = np.zeros(len(picks), dtype=int)
    failure = {}
    found, members_of = [], []
    unlocated = {name: [] for name in UNLOCATED_COLUMNS}
    later = _HeardAgain(medium, xyz, grid, model, locator, source_depth_m, picks, sigma,
                        picker, jumps)
    fitter = _Fitter(picks, sigma, model, locator, need)
    bar = Progress(len(picks), label, enabled=progress)
    t = picks.time_s
    known = {}  # each seed's best source, while all its picks are free
    while True:
        free = np.flatnonzero(state == _FREE)
        bar.advance(len(picks) - free.size - bar.done)
        if free.size == 0:
            break
        first = free[0]
        seeds = free[t[free] <= t[first] + spread]
        pool = free[t[free] <= t[first] + 2 * spread]
        count, node, members, origin = _seed_sources(seeds, pool, known, picks, sigma, grid,
                                                     locator.n_sigma)
        if count[0] < need:
            # No source explains the earliest free pick on enough channels.
            taken = (state != _HEARD_AGAIN) & (state != _FREE)
            state[first] = _HEARD_AGAIN if later.explains([first], taken) else _LONE
            lone_best[first] = count[0]
            continue
        # The candidates that explain the most channels first; of those, the
        # earliest: a jump's later sound can mimic a source only after it.
        # One that cannot be located gives way to the next (another seed's
        # group may hold the right pick where its own took a wrong one).
        ranked, seen = [], set()  # the window's distinct candidates, up to locator.candidates
        for best in np.lexsort((origin, -count)):
            if count[best] < need or len(ranked) == locator.candidates:
                break
            group = frozenset(members[best].tolist())
            if group not in seen:
                seen.add(group)
                ranked.append(best)
        fits = {}

        def fit(b):
            if b not in fits:
                fits[b] = fitter.fit(members[b], grid.x_m[node[b]], grid.y_m[node[b]], pool)
            return fits[b]

        def refusal(solution):
            """Why a fit is no location (step 5 of the module docstring), or None."""
            if isinstance(solution, str):
                return solution
            x, y, _, covariance = solution[1][:4]
            if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi):
                return f"located at ({x:.1f}, {y:.1f}) m, outside the search region"
            error = float(np.sqrt(max(covariance[0, 0], covariance[1, 1])))
            if error > max(x_hi - x_lo, y_hi - y_lo):
                return (f"its picks on {len(solution[0])} channels do not place it: "
                        f"±{error:.3g} m, wider than the search region")
            return None

        def heard_as_jump():
            """The first candidate that locates and whose own seafloor paths
            were heard: it is a jump, whatever earlier sound it also fits."""
            for b in ranked:
                solution = fit(b)
                if refusal(solution) is None and \
                        later.own_paths_heard(solution[0], *solution[1][:4], state == _FREE):
                    return solution
            return None

        reasons = []
        for best in ranked:
            solution = fit(best)
            taken = (state != _HEARD_AGAIN) & (state != _FREE)
            fitted = members[best] if isinstance(solution, str) else solution[0]
            echoes = later.echoes(fitted)
            if echoes.size or later.explains(fitted, taken):
                jump = heard_as_jump()
                if jump is None and echoes.size:
                    # Seafloor paths of a located jump on some channels: they
                    # go, and what is left is tried again (with other picks,
                    # or alone).
                    state[echoes] = _HEARD_AGAIN
                    break
                if jump is None:
                    # Only its earliest pick is taken for heard again: a later
                    # jump's first arrivals on some channels may have joined
                    # seafloor paths on others, and are tried again in their own.
                    state[fitted[np.argmin(t[fitted])]] = _HEARD_AGAIN
                    break
                solution = jump
            reason = refusal(solution)
            if reason is not None:
                reasons.append(reason)
                continue
            group, (x, y, t0, covariance, residual, _) = solution
            state[group] = _JUMP
            later.add(t0, model(x, y), group, x, y, covariance)
            found.append((t0, x, y, np.sqrt(covariance[0, 0]), np.sqrt(covariance[1, 1]),
                          covariance[0, 1], np.sqrt(covariance[2, 2]), len(group), residual,
                          float(np.median(picks.snr_db[group]))))
            members_of.append(np.sort(group))
            break
        if reasons and len(reasons) == len(ranked):
            # None could be located: the earliest pick of the best is let go,
            # with the best's reason; the rest are tried again without it.
            group = members[int(np.lexsort((origin, -count))[0])]
            let_go = group[np.argmin(t[group])]
            state[let_go] = _UNLOCATED
            failure[let_go] = reasons[0]
    bar.close()
    for part in _detections(picks, state == _LONE, spread):
        _unlocated_row(unlocated, picks, part, f"no source explains its picks on {need} "
                       f"channels (at most {int(lone_best[part].max())})")
    for part in _detections(picks, state == _UNLOCATED, spread):
        # picks let go because no candidate that held them could be located
        _unlocated_row(unlocated, picks, part, failure[part[0]])
    return state, found, members_of, unlocated, later.span


def _associate_again(picks, guided, first, gap_s, setting, progress):
    """The picks with the guided ones, and the association made again where
    they are: over each stretch of the record that holds a guided pick (picks
    less than ``gap_s`` apart). Across a longer gap no step of the
    association reads (its windows, seafloor paths and bursts are shorter),
    so the other stretches keep what ``first`` (state, rows, members,
    unlocated) found for them."""
    state, found, members_of, unlocated = first
    merged = picks.with_guided(*guided)
    old = np.flatnonzero(~merged.guided)  # where each earlier pick now stands
    t = merged.time_s
    stretch = np.concatenate([[0], np.cumsum(np.diff(t) > gap_s)])
    again = np.isin(stretch, stretch[merged.guided])
    redo = np.flatnonzero(again)
    state_redo, found_redo, members_redo, unlocated_redo, _ = _associate(
        merged.subset(redo), *setting, progress, "association with guided picks")
    new_state = np.empty(len(merged), dtype=int)
    new_state[old] = state
    new_state[redo] = state_redo
    kept = [i for i, members in enumerate(members_of) if not again[old[members[0]]]]
    kept_rows = [i for i, t_first in enumerate(unlocated["t_first_s"])
                 if not again[np.searchsorted(t, t_first)]]
    return merged, (new_state, [found[i] for i in kept] + found_redo,
                    [old[members_of[i]] for i in kept] + [redo[m] for m in members_redo],
                    {name: [values[i] for i in kept_rows] + unlocated_redo[name]
                     for name, values in unlocated.items()})


def _guided_picks(picks, state, medium, xyz, grid, model, locator, need, bounds,
                  source_depth_m, picker, jumps):
    """Onsets on the channels that a source heard on one channel fewer than a
    location needs misses (step 6 of the module docstring): (channel, time
    (s), standard error (s), SNR (dB), rise (dB)) of each, or None if there
    are none."""
    if need < 4 or need < xyz.shape[0]:
        # Three picks fix a source and leave nothing to check it with; with
        # more hydrophones than a location needs, one short of it is heard
        # by few of them, and eight or sixteen located as many without.
        return None
    open_picks = np.flatnonzero((state == _LONE) | (state == _UNLOCATED))
    if open_picks.size < need - 1:
        return None
    sigma = _sigma(picks, locator, medium)
    # as many seeds at a time as the association's windows hold: best_sources
    # keeps (channels × seeds × nodes) arrays
    sources = [best_sources(seeds, picks.channel, picks.time_s, sigma, open_picks, grid,
                            locator.n_sigma)
               for seeds in np.array_split(open_picks, -(-open_picks.size // _GUIDED_SEEDS))]
    fitter = _Fitter(picks, sigma, model, locator, need)
    x_lo, x_hi, y_lo, y_hi = bounds
    added, seen = [], set()
    for heard, at, group in ((c, g, m) for count, _, node, members, _ in sources
                             for c, g, m in zip(count, node, members)):
        key = frozenset(group.tolist())
        if heard != need - 1 or key in seen:
            continue
        seen.add(key)
        solution = fitter.least_squares(group, grid.x_m[at], grid.y_m[at])
        if solution is None or not (x_lo <= solution[0] <= x_hi and y_lo <= solution[1] <= y_hi):
            continue
        x, y, t0, covariance = solution[:4]
        missing = np.setdiff1d(np.arange(xyz.shape[0]), picks.channel[group])
        times, slopes = model(x, y, missing, gradient=True)
        jac = np.column_stack([slopes[:, 0], slopes[:, 1], np.ones(missing.size)])
        spread = np.einsum("ij,jk,ik->i", jac, covariance, jac)
        half = locator.n_sigma * np.sqrt(np.maximum(spread, 0.0)
                                         + _model_variance(locator, medium))
        for channel, expected, width in zip(missing, t0 + times, half):
            mine = picks.time_s[picks.channel == channel]
            # A window wider than AIC's checks nothing; a channel with a
            # pick in the window has had its say.
            if width > picker.aic_before_s or np.any(np.abs(mine - expected) <= width):
                continue
            earlier = mine[mine < expected - width]
            onset = pick_near(picks, channel, expected - width, expected + width,
                              earlier.max() if earlier.size else -np.inf, picker)
            if onset is not None and not any(c == channel and abs(o[0] - onset[0]) < o[1]
                                             for c, *o in added):
                added.append((channel, *onset))
    if not added:
        return None
    return tuple(np.array(column) for column in zip(*added))


def _seed_sources(seeds, pool, known, picks, sigma, grid, n_sigma):
    """:func:`.associate.best_sources` of ``seeds``, from ``known`` for those
    whose picks are all still in ``pool`` (taking picks away can only take
    channels from another node), computed for the rest and kept."""
    free = set(pool.tolist())
    for seed in [s for s in known if not free.issuperset(known[s][2].tolist())]:
        del known[seed]
    new = np.array([s for s in seeds if s not in known], dtype=int)
    if new.size:
        for row in zip(new, *best_sources(new, picks.channel, picks.time_s, sigma, pool, grid,
                                          n_sigma)):
            known[row[0]] = (row[1], row[3], row[4], row[5])
    rows = [known[s] for s in seeds]
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
            [r[2] for r in rows], np.array([r[3] for r in rows]))


def _detections(picks, selected, spread):
    """The ``selected`` picks gathered into detections, runs of picks less
    than ``spread`` apart: a list of index arrays."""
    index = np.flatnonzero(selected)
    starts = np.concatenate([[0], np.flatnonzero(np.diff(picks.time_s[index]) > spread) + 1,
                             [index.size]])
    return [index[lo:hi] for lo, hi in zip(starts[:-1], starts[1:]) if hi > lo]


def _unlocated_row(unlocated, picks, part, reason):
    unlocated["t_first_s"].append(float(picks.time_s[part[0]]))
    unlocated["channels"].append(int(np.unique(picks.channel[part]).size))
    unlocated["reason"].append(reason)


class _HeardAgain:
    """Seafloor paths, recognised as the jumps that made them heard again.

    A group of picks is heard again when a source at some grid node, at one
    origin time, sent them along one seafloor path k
    (:func:`.traveltime.water_leg_times`): their times less the path-k
    travel times from the node agree within the χ² test at ``confidence``
    (each pick's standard error and ``multiple_sigma_s`` in quadrature), and
    that source was heard first: its first arrivals, from the same node at
    the same origin time, fall on all channels but one on a pick already
    taken (in a located jump or left out), or where the record was loud (the
    STA the picker's ``noise_db`` above the noise) from a source that could
    be of a located jump's burst: within ``burst_s`` of its origin and no
    farther from it than the crack runs in between (``crack_speed_m_s``,
    plus the location's 3σ reach), where the onsets of the burst's jumps
    are lost in its sound. (Loud sound alone is no evidence: after a burst
    the record is loud for tens of milliseconds, and any node would do.)
    A lone pick is heard again on
    the same terms. Loudness tells apart what timing cannot (a symmetric
    array hears a jump near its middle with the same delays between its
    hydrophones as that jump's seafloor paths): the n-th pair of paths
    (n = 0, 1, 2) is at most :func:`seafloor_path_excess_db` (in the
    medium's own field, for the record's jumps, at each hydrophone's depth)
    plus ``excess_margin_db`` louder than the first arrival heard on the same
    channel (a pick's ``snr_db``): in 30 m of water the first pair, steep and
    off the seafloor once, is some 25 dB weaker at 2 m and up to a few dB
    louder at 40 m; each further pair some 15 dB weaker.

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
        self.located = []  # (t0, first-arrival times at each channel, x, y, 3σ reach)
        self.predicted = []  # each located jump's seafloor paths: see echoes

    def add(self, t0, first_s, group, x_m, y_m, covariance):
        """A located jump: origin time (s), first-arrival travel times to each
        channel (s), its picks, position (m), covariance of (x, y, t₀)."""
        self.located.append((t0, first_s, x_m, y_m, self.n_sigma * np.sqrt(
            np.linalg.eigvalsh(covariance[:2, :2]).max())))
        self.predicted.append(self._own_paths(t0, first_s, group, x_m, y_m, covariance))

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
        recent = [row for row in self.located if t.min() - row[0] < self.span]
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
            half_cell = self.grid.step_m / np.sqrt(2.0)
            heard = np.zeros(arrival.shape, dtype=bool)
            louder = np.zeros(nodes.size, dtype=bool)
            near = np.zeros(nodes.size, dtype=bool)
            for t0, _, x, y, error in recent:
                gap = np.abs(mean[nodes] - t0)
                near |= (gap <= self.burst_s) & (
                    np.hypot(self.grid.x_m[nodes] - x, self.grid.y_m[nodes] - y)
                    <= self.crack_speed_m_s * gap + error + half_cell)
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
                    heard[j] = hit.any(axis=0)
                    level = np.maximum(level, np.where(hit, picks.snr_db[mine][:, None],
                                                       -np.inf).max(axis=0))
                heard[j] |= (level >= self.loud_db) & near
                if np.any(c == j):
                    louder |= (picks.snr_db[group][c == j].max() - level
                               > np.interp(self.range_m[j, nodes], self.bound_ranges_m,
                                           self.excess[j, n]))
            if np.any((heard.sum(axis=0) >= self.evidence) & ~louder):
                return True
        return False


class _Fitter:
    """Least squares over (x, y, t₀) for a group of picks, with the picks of
    every channel taken again at each solution (see the module docstring)."""

    def __init__(self, picks, sigma, model, locator, need):
        self.picks, self.sigma, self.model, self.need = picks, sigma, model, need
        self.n_sigma = locator.n_sigma
        self.confidence = locator.confidence

    def fit(self, group, x0, y0, pool):
        """(picks, (x, y, t0, covariance, rms residual)) or the reason it failed."""
        group = np.asarray(group)
        start = (x0, y0)
        for _ in range(5):
            solution = self.least_squares(group, *start)
            if solution is None:
                return (f"the least squares did not converge on its {len(group)} picks")
            regrouped = self._regroup(solution, pool)
            if set(regrouped) == set(group):
                break
            group, start = regrouped, solution[:2]
            if len(group) < self.need:
                return (f"{len(group)} picks fit its position, {self.need} needed")
        while True:
            chi2, dof = solution[-1], len(group) - 3
            if dof <= 0 or chi2 <= stats.chi2.ppf(self.confidence, dof):
                return group, solution
            if len(group) <= self.need:
                return (f"its picks on {len(group)} channels fit no single source "
                        f"(χ² {chi2:.0f} for {dof} degree(s) of freedom; overlapping jumps?)")
            x, y, t0 = solution[:3]
            expected = t0 + self.model(x, y, self.picks.channel[group])
            worst = np.argmax(np.abs(self.picks.time_s[group] - expected) / self.sigma[group])
            group = np.delete(group, worst)
            solution = self.least_squares(group, x, y)
            if solution is None:
                return (f"the least squares did not converge on its {len(group)} picks")

    def _regroup(self, solution, pool):
        """At the solution, per channel, the pick of ``pool`` (free picks)
        nearest its predicted time, if it lies within n_sigma of it."""
        x, y, t0, covariance = solution[:4]
        picks = self.picks
        candidates = pool
        channels = np.unique(picks.channel[candidates])
        times, slopes = self.model(x, y, channels, gradient=True)
        jac = np.column_stack([slopes[:, 0], slopes[:, 1], np.ones(channels.size)])
        var_prediction = np.maximum(np.einsum("ij,jk,ik->i", jac, covariance, jac), 0.0)
        chosen = []
        for channel, expected, var in zip(channels, t0 + times, var_prediction):
            mine = candidates[picks.channel[candidates] == channel]
            residual = picks.time_s[mine] - expected
            i = int(np.argmin(np.abs(residual)))
            if abs(residual[i]) <= self.n_sigma * np.sqrt(self.sigma[mine[i]] ** 2 + var):
                chosen.append(mine[i])
        return np.array(chosen, dtype=int)

    def least_squares(self, group, x0, y0):
        """(x, y, t0, covariance, rms residual, χ²) or None."""
        picks = self.picks
        channels = picks.channel[group]
        t_start = float(np.average(picks.time_s[group] - self.model(x0, y0, channels),
                                   weights=self.sigma[group] ** -2))
        # The origin is fitted as an offset from t_start: the solver's steps
        # and tolerances are relative to the unknowns' size, which a record
        # stamped in UNIX time (1.7e9 s) would make seconds wide.
        t_obs, s = picks.time_s[group] - t_start, self.sigma[group]

        def residuals(u):
            return (t_obs - u[2] - self.model(u[0], u[1], channels)) / s

        def jacobian(u):
            _, grad = self.model(u[0], u[1], channels, gradient=True)
            return -np.column_stack([grad[:, 0], grad[:, 1], np.ones(len(group))]) / s[:, None]

        fit = optimize.least_squares(residuals, [x0, y0, 0.0], jac=jacobian, method="lm",
                                     x_scale=[1.0, 1.0, 1e-3])
        if not fit.success:
            return None
        chi2 = float(np.sum(fit.fun ** 2))
        dof = len(group) - 3
        try:
            covariance = np.linalg.inv(fit.jac.T @ fit.jac)
        except np.linalg.LinAlgError:
            return None
        if dof > 0:
            covariance *= max(1.0, chi2 / dof)
        residual_s = float(np.sqrt(np.mean((fit.fun * s) ** 2)))
        x, y, offset = (float(v) for v in fit.x)
        return x, y, t_start + offset, covariance, residual_s, chi2
