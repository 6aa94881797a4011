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
   them be, is that source heard again (:class:`.heardagain.HeardAgain`), and so is a
   lone pick that falls on one. Of such a candidate only the earliest pick
   is used up and the window tried again: a later jump's first arrivals on
   some channels can join seafloor paths on others in one candidate. The
   picks of a candidate that fall, on two channels or more, on a located
   jump's own seafloor paths predicted within their errors are used up as
   heard again, and the rest tried again. Either way, a candidate that
   locates and whose own seafloor paths follow, picked on all channels but
   one, is a jump (:meth:`.heardagain.HeardAgain.own_paths_heard`): a jump can come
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
import time

import numpy as np
from scipy import optimize, stats

from .associate import SourceGrid, best_sources
from .detect import CATALOGUE_PICKER, pick_near, pick_record
from .heardagain import HeardAgain
from .hydrophones import check_in_water, hydrophone_array
from .progress import Progress
from .source import CrackSource
from .traveltime import ArrayTravelTimes, first_sound_depth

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
        Added to :func:`.heardagain.seafloor_path_excess_db`, dB: a burst's seafloor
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

    def without(self, rows, reasons):
        """This location with the located jumps ``rows`` (a boolean mask) let
        go, each as a detection not located with its reason (a list, one
        per jump let go)."""
        keep = ~np.asarray(rows, dtype=bool)
        unlocated = {name: list(values) for name, values in self.unlocated.items()}
        state = self.pick_state.copy()
        for i, reason in zip(np.flatnonzero(~keep), reasons):
            state[self.members[i]] = _UNLOCATED
            _unlocated_row(unlocated, self.picks, self.members[i], reason)
        unlocated = _in_time_order(unlocated)
        located = {name: values[keep] for name, values in self.located.items()}
        meta = dict(self.meta, **_counts(self.picks, state, located, unlocated))
        return Location(located=located,
                        members=[m for m, kept in zip(self.members, keep) if kept],
                        unlocated=unlocated, picks=self.picks, meta=meta, pick_state=state)


def _in_time_order(unlocated):
    """The detections not located (:data:`UNLOCATED_COLUMNS`) by their first pick's time."""
    order = np.argsort(unlocated["t_first_s"], kind="stable")
    return {name: [values[i] for i in order] for name, values in unlocated.items()}


def _counts(picks, state, located, unlocated):
    """What ``meta`` counts of the picks' states (:data:`PICK_STATES`), the
    located jumps and the detections not located."""
    jump = state == _JUMP
    return {"picks_in_located_jumps": int(np.count_nonzero(jump)),
            "guided_picks_in_located_jumps": int(np.count_nonzero(picks.guided & jump)),
            "picks_heard_again": int(np.count_nonzero(state == _HEARD_AGAIN)),
            "picks_unexplained": int(np.count_nonzero(state == _LONE)),
            "picks_in_unlocated": int(np.count_nonzero(state == _UNLOCATED)),
            "located": int(located["t0_s"].size), "unlocated": len(unlocated["reason"])}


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
        arrivals (:func:`.heardagain.seafloor_path_excess_db`) is theirs.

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
    *first, horizon = _Association(picks, *setting).run(progress)
    guided = _guided_picks(picks, first[0], *setting) if locator.guided else None
    if guided is not None:
        picks, first = _associate_again(picks, guided, first, horizon + 2 * grid.spread_s,
                                        setting, progress)
    state, found, members_of, unlocated = first
    order = np.argsort([row[0] for row in found], kind="stable")
    located = {name: np.array([found[i][k] for i in order],
                              dtype=int if name == "channels" else float)
               for k, name in enumerate(LOCATED_COLUMNS)}
    unlocated = _in_time_order(unlocated)
    meta = {
        "picker": asdict(picker), "locator": asdict(locator),
        "region_m": [x_lo, x_hi, y_lo, y_hi], "hydrophones_xyz_m": xyz.tolist(),
        "source_depth_m": first_sound_depth(medium, source_depth_m),
        "grid_nodes": int(grid.x_m.size), "arrival_spread_s": spread,
        "picks": len(picks),
        "picks_per_channel": np.bincount(picks.channel, minlength=xyz.shape[0]).tolist(),
        "guided_picks": int(np.count_nonzero(picks.guided)),
        **_counts(picks, state, located, unlocated),
        "noise_level_pa2": picks.noise_pa2.tolist(),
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


class _Association:
    """Steps 2–5 of the module docstring on ``picks``: each window's
    candidate sources tried in turn, until one is located, its picks are
    heard again, or none can be; :meth:`run` gives each pick's state, the
    located jumps' rows, their picks, the unlocated detections, and how long
    after a pick the association may still read it (s: seafloor paths and
    bursts)."""

    def __init__(self, picks, medium, xyz, grid, model, locator, need, bounds, source_depth_m,
                 picker, jumps):
        self.picks, self.grid, self.model = picks, grid, model
        self.locator, self.need, self.bounds = locator, need, bounds
        self.sigma = _sigma(picks, locator, medium)
        self.state = np.full(len(picks), _FREE)
        self.lone_best = np.zeros(len(picks), dtype=int)
        self.failure = {}
        self.found, self.members_of = [], []
        self.later = HeardAgain(medium, xyz, grid, model, locator, source_depth_m, picks,
                                self.sigma, picker, jumps)
        self.fitter = _Fitter(picks, self.sigma, model, locator, need)
        self.known = {}  # each seed's best source, while all its picks are free

    def run(self, progress, label="association"):
        """Every window, from the earliest free pick on, until no pick is free."""
        picks, state = self.picks, self.state
        bar = Progress(len(picks), label, enabled=progress)
        while True:
            free = np.flatnonzero(state == _FREE)
            bar.advance(len(picks) - free.size - bar.done)
            if free.size == 0:
                break
            self._window(free)
        bar.close()
        unlocated = {name: [] for name in UNLOCATED_COLUMNS}
        spread = self.grid.spread_s
        for part in _detections(picks, state == _LONE, spread):
            _unlocated_row(unlocated, picks, part, f"no source explains its picks on "
                           f"{self.need} channels (at most {int(self.lone_best[part].max())})")
        for part in _detections(picks, state == _UNLOCATED, spread):
            # picks let go because no candidate that held them could be located
            _unlocated_row(unlocated, picks, part, self.failure[part[0]])
        return state, self.found, self.members_of, unlocated, self.later.span

    def _window(self, free):
        """The window of the earliest free pick: its picks' best sources, tried
        in turn (see :meth:`_try`)."""
        t, state, spread = self.picks.time_s, self.state, self.grid.spread_s
        first = free[0]
        seeds = free[t[free] <= t[first] + spread]
        pool = free[t[free] <= t[first] + 2 * spread]
        count, node, members, origin = _seed_sources(seeds, pool, self.known, self.picks,
                                                     self.sigma, self.grid,
                                                     self.locator.n_sigma)
        if count[0] < self.need:
            # No source explains the earliest free pick on enough channels.
            state[first] = _HEARD_AGAIN if self.later.explains([first], self._taken()) else _LONE
            self.lone_best[first] = count[0]
            return
        # The candidates that explain the most channels first; of those, the
        # earliest: a jump's later sound can mimic a source only after it.
        # One that cannot be located gives way to the next (another seed's
        # group may hold the right pick where its own took a wrong one).
        best_first = np.lexsort((origin, -count))
        ranked, seen = [], set()  # the window's distinct candidates, up to locator.candidates
        for best in best_first:
            if count[best] < self.need or len(ranked) == self.locator.candidates:
                break
            group = frozenset(members[best].tolist())
            if group not in seen:
                seen.add(group)
                ranked.append(best)
        fits = {}

        def fit(b):
            if b not in fits:
                fits[b] = self.fitter.fit(members[b], self.grid.x_m[node[b]],
                                          self.grid.y_m[node[b]], pool)
            return fits[b]

        reasons = []
        for best in ranked:
            reason = self._try(fit(best), members[best], ranked, fit)
            if reason is None:
                return
            reasons.append(reason)
        if not reasons:
            return
        # None could be located: the earliest pick of the best is let go,
        # with the best's reason; the rest are tried again without it.
        group = members[int(best_first[0])]
        let_go = group[np.argmin(t[group])]
        state[let_go] = _UNLOCATED
        self.failure[let_go] = reasons[0]

    def _try(self, solution, members, ranked, fit):
        """One candidate: located (its picks a jump's), or its picks heard
        again (seafloor paths of a located jump, or an earlier sound), and
        None; else why it is no location."""
        state, later = self.state, self.later
        fitted = members if isinstance(solution, str) else solution[0]
        echoes = later.echoes(fitted)
        if echoes.size or later.explains(fitted, self._taken()):
            jump = self._heard_as_jump(ranked, fit)
            if jump is None and echoes.size:
                # Seafloor paths of a located jump on some channels: they
                # go, and what is left is tried again (with other picks,
                # or alone).
                state[echoes] = _HEARD_AGAIN
                return None
            if jump is None:
                # Only its earliest pick is taken for heard again: a later
                # jump's first arrivals on some channels may have joined
                # seafloor paths on others, and are tried again in their own.
                state[fitted[np.argmin(self.picks.time_s[fitted])]] = _HEARD_AGAIN
                return None
            solution = jump
        reason = self._refusal(solution)
        if reason is not None:
            return reason
        group, (x, y, t0, covariance, residual, _) = solution
        state[group] = _JUMP
        later.add(t0, self.model(x, y), group, x, y, covariance)
        self.found.append((t0, x, y, np.sqrt(covariance[0, 0]), np.sqrt(covariance[1, 1]),
                           covariance[0, 1], np.sqrt(covariance[2, 2]), len(group), residual,
                           float(np.median(self.picks.snr_db[group]))))
        self.members_of.append(np.sort(group))
        return None

    def _taken(self):
        """The picks of located jumps, or let go."""
        return (self.state != _HEARD_AGAIN) & (self.state != _FREE)

    def _heard_as_jump(self, ranked, fit):
        """The first candidate that locates and whose own seafloor paths
        were heard: it is a jump, whatever earlier sound it also fits."""
        for b in ranked:
            solution = fit(b)
            if self._refusal(solution) is None and \
                    self.later.own_paths_heard(solution[0], *solution[1][:4],
                                               self.state == _FREE):
                return solution
        return None

    def _refusal(self, solution):
        """Why a fit is no location (step 5 of the module docstring), or None."""
        if isinstance(solution, str):
            return solution
        x_lo, x_hi, y_lo, y_hi = self.bounds
        x, y, _, covariance = solution[1][:4]
        if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi):
            return f"located at ({x:.1f}, {y:.1f}) m, outside the search region"
        error = float(np.sqrt(max(covariance[0, 0], covariance[1, 1])))
        if error > max(x_hi - x_lo, y_hi - y_lo):
            return (f"its picks on {len(solution[0])} channels do not place it: "
                    f"±{error:.3g} m, wider than the search region")
        return None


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
    state_redo, found_redo, members_redo, unlocated_redo, _ = _Association(
        merged.subset(redo), *setting).run(progress, "association with guided picks")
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
