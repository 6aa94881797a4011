"""Crack jumps detected and located from a multichannel record.

1. Picks: onsets on every channel (:mod:`.detect`).
2. Association: in time order, each pick not yet used seeds a detection; on
   every other channel the picks that could belong to the same source (their
   time difference to the seed within the largest travel-time difference of
   the two hydrophones over the search region) are candidates, and every
   combination of one candidate per channel (or none) is scored by the best
   χ² of its picks over a grid of source positions.
3. Location: from the best-scoring combinations, least squares over
   (x, y, t₀) with the first-arrival times of the layered medium
   (:mod:`.traveltime`), each pick weighted by its standard error (the
   picker's, and ``model_sigma_s`` for the travel-time model and the
   source's extent, in quadrature). The first combination that passes the χ²
   test at ``confidence`` (with at least ``min_channels`` picks, so that the
   test has something to test) is the jump; its standard errors are those of
   the least squares, scaled up by √(χ²/dof) when that exceeds one.
4. What cannot be located is said, not guessed: a detection with picks on
   too few channels, or whose picks fit no single source (overlapping jumps),
   or whose position falls outside the search region, is listed as unlocated
   with the reason; so is a group of picks that falls where the paths via
   the seafloor of an earlier detection arrive (:func:`.traveltime.water_leg_times`):
   they are that jump heard again.
"""
from dataclasses import asdict, dataclass, field
import itertools
import time

import numpy as np
from scipy import optimize, stats

from .detect import Picker, pick_record
from .hydrophones import check_in_water, hydrophone_array
from .traveltime import TravelTimeTable, water_leg_times

LOCATED_COLUMNS = ("t0_s", "x_m", "y_m", "sx_m", "sy_m", "channels", "residual_s", "snr_db")
UNLOCATED_COLUMNS = ("t_first_s", "channels", "reason")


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
        onset against the exact field (0.05 ms, :mod:`.traveltime`) and the
        extent of a metre-long jump (its first sound comes from its start).
    confidence : float
        The χ² test's level: picks that fit worse than this are not one source.
    grid_step_m : float
        Spacing of the grid of trial positions, m.
    margin_m : float
        How far beyond the region (the floe, or the array) a jump may lie, m.
    candidates : int
        Candidates kept per channel, nearest the seed in time.
    multiple_tolerance_s : float
        How close a pick must be to a predicted seafloor path to be taken for
        one, s.
    multiple_orders : int
        Seafloor paths predicted per located jump (pairs of water legs); 5
        reach past 0.2 s in 30 m of water, as long as a jump reverberates.
    unlocated_orders : int
        The same for a detection that was not located, whose paths can only
        be bracketed (the strongest, first pairs).
    """

    min_channels: int = 4
    model_sigma_s: float = 1e-4
    confidence: float = 0.999
    grid_step_m: float = 0.5
    margin_m: float = 5.0
    candidates: int = 3
    multiple_tolerance_s: float = 1e-3
    multiple_orders: int = 5
    unlocated_orders: int = 2

    def __post_init__(self):
        if int(self.min_channels) != self.min_channels or self.min_channels < 3:
            raise ValueError(f"Locator.min_channels must be a whole number >= 3, "
                             f"got {self.min_channels!r}")
        if not 0.5 < self.confidence < 1.0:
            raise ValueError(f"Locator.confidence must be in (0.5, 1), got {self.confidence!r}")
        for name in ("model_sigma_s", "grid_step_m", "multiple_tolerance_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Locator.{name} must be positive, got {getattr(self, name)!r}")


@dataclass
class Location:
    """What :func:`locate` found.

    Attributes
    ----------
    located : dict of ndarrays
        One entry per located jump, the columns of :data:`LOCATED_COLUMNS`.
    unlocated : dict of lists
        Detections not located: :data:`UNLOCATED_COLUMNS`.
    picks : Picks
    meta : dict
        Settings, region, counts, timings.
    """

    located: dict
    unlocated: dict
    picks: object
    meta: dict = field(default_factory=dict)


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


def locate(record, medium, region=None, picker=Picker(), locator=Locator(),
           source_depth_m=None):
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
        Depth of the sources in the ice, m; None: mid-thickness.

    Returns
    -------
    Location
    """
    clock = time.perf_counter()
    xyz = check_array(record, medium)
    if region is None:
        region = (xyz[:, 0].min(), xyz[:, 0].max(), xyz[:, 1].min(), xyz[:, 1].max())
    x_lo, x_hi, y_lo, y_hi = (float(v) for v in region)
    m = locator.margin_m
    x_lo, x_hi, y_lo, y_hi = x_lo - m, x_hi + m, y_lo - m, y_hi + m
    grid_x, grid_y = np.meshgrid(np.arange(x_lo, x_hi + 1e-9, locator.grid_step_m),
                                 np.arange(y_lo, y_hi + 1e-9, locator.grid_step_m))
    grid_x, grid_y = grid_x.ravel(), grid_y.ravel()
    corners = np.array([[x_lo, y_lo], [x_lo, y_hi], [x_hi, y_lo], [x_hi, y_hi]])
    reach = np.hypot(xyz[:, None, 0] - corners[None, :, 0],
                     xyz[:, None, 1] - corners[None, :, 1]).max()
    tables = {z: TravelTimeTable(medium, z, reach + 1.0, source_depth_m)
              for z in np.unique(xyz[:, 2])}
    model = _Model(xyz, tables)
    grid_times = model.times(grid_x, grid_y)  # (channels, grid points)
    # The largest time difference a source in the region can make between two
    # hydrophones; and how much later than the first arrival its seafloor
    # paths come, at each hydrophone.
    spread = np.abs(grid_times[:, None, :] - grid_times[None, :, :]).max(axis=2)
    grid_r = np.hypot(grid_x[None, :] - xyz[:, :1], grid_y[None, :] - xyz[:, 1:2])
    paths = np.stack([water_leg_times(medium, grid_r[j], xyz[j, 2], locator.unlocated_orders,
                                      source_depth_m)
                      for j in range(xyz.shape[0])])  # (channels, paths, grid)
    # later[i, j, k]: the range of delays, over the region, from a first
    # arrival at hydrophone i to seafloor path k at hydrophone j.
    delay = paths[None, :, :, :] - grid_times[:, None, None, :]
    later = np.stack([delay.min(axis=3), delay.max(axis=3)], axis=-1)
    setup_s = time.perf_counter() - clock

    clock = time.perf_counter()
    picks = pick_record(record, picker)
    pick_s = time.perf_counter() - clock

    clock = time.perf_counter()
    need = min(locator.min_channels, xyz.shape[0])
    sigma = np.hypot(picks.sigma_s, locator.model_sigma_s)
    used = np.zeros(len(picks), bool)
    located = {name: [] for name in LOCATED_COLUMNS}
    unlocated = {name: [] for name in UNLOCATED_COLUMNS}
    detections = []  # ({channel: pick}, located (x, y, t0) or None)
    seafloor_groups = 0
    for seed in range(len(picks)):
        if used[seed]:
            continue
        group = _candidates(picks, used, seed, spread, locator.candidates)
        # A seed where a located jump's seafloor path arrives is that path.
        if _explained_by_seafloor(picks, [seed], detections, later, medium, xyz,
                                  locator, source_depth_m, located_only=True):
            used[seed] = True
            continue
        channels_with_picks = len(group)
        if channels_with_picks < need:
            used[seed] = True
            unlocated["t_first_s"].append(picks.time_s[seed])
            unlocated["channels"].append(channels_with_picks)
            unlocated["reason"].append(f"picks on {channels_with_picks} channel(s), "
                                       f"{need} needed")
            detections.append(({picks.channel[seed]: seed}, None))
            continue
        best = _best_combination(picks, sigma, group, need, grid_times, grid_x, grid_y,
                                 model, locator)
        if best is None:
            used[seed] = True
            first = {picks.channel[i]: i for i in _earliest(picks, group)}
            if _explained_by_seafloor(picks, _earliest(picks, group), detections, later,
                                      medium, xyz, locator, source_depth_m):
                seafloor_groups += 1
                continue
            unlocated["t_first_s"].append(picks.time_s[seed])
            unlocated["channels"].append(channels_with_picks)
            unlocated["reason"].append("the picks fit no single source (overlapping jumps?)")
            detections.append((first, None))
            continue
        members, solution = best
        if _explained_by_seafloor(picks, members, detections, later, medium, xyz,
                                  locator, source_depth_m):
            used[members] = True
            seafloor_groups += 1
            continue
        used[members] = True
        x, y, t0, sx, sy, residual = solution
        if not (x_lo <= x <= x_hi and y_lo <= y <= y_hi):
            unlocated["t_first_s"].append(picks.time_s[seed])
            unlocated["channels"].append(len(members))
            unlocated["reason"].append(f"located at ({x:.1f}, {y:.1f}) m, outside the "
                                       "search region")
            detections.append(({picks.channel[i]: i for i in members}, None))
            continue
        for name, value in zip(LOCATED_COLUMNS, (t0, x, y, sx, sy, len(members), residual,
                                                 float(np.median(picks.snr_db[members])))):
            located[name].append(value)
        detections.append(({picks.channel[i]: i for i in members}, (x, y, t0)))
    located = {name: np.array(values, dtype=int if name == "channels" else float)
               for name, values in located.items()}
    meta = {
        "picker": asdict(picker), "locator": asdict(locator),
        "region_m": [x_lo, x_hi, y_lo, y_hi], "hydrophones_xyz_m": xyz.tolist(),
        "source_depth_m": (medium.ice.thickness_m / 2.0 if source_depth_m is None
                           else source_depth_m),
        "picks_per_channel": np.bincount(picks.channel, minlength=xyz.shape[0]).tolist(),
        "noise_level_pa2": picks.noise_pa2.tolist(),
        "located": int(located["t0_s"].size), "unlocated": len(unlocated["reason"]),
        "seafloor_path_groups": seafloor_groups,
        "timings_s": {"setup": setup_s, "picking": pick_s,
                      "association_and_location": time.perf_counter() - clock},
    }
    return Location(located=located, unlocated=unlocated, picks=picks, meta=meta)


class _Model:
    """First-arrival times from a position to every hydrophone, and their gradient."""

    def __init__(self, xyz, tables):
        self.xyz = xyz
        self.tables = [tables[z] for z in xyz[:, 2]]

    def times(self, x, y, channels=None, gradient=False):
        channels = range(self.xyz.shape[0]) if channels is None else channels
        rows, slopes = [], []
        for i in channels:
            dx, dy = np.asarray(x) - self.xyz[i, 0], np.asarray(y) - self.xyz[i, 1]
            r = np.hypot(dx, dy)
            t, p = self.tables[i](r)
            rows.append(t)
            if gradient:
                r = np.maximum(r, 1e-9)
                slopes.append(np.stack([p * dx / r, p * dy / r], axis=-1))
        return (np.array(rows), np.array(slopes)) if gradient else np.array(rows)


def _candidates(picks, used, seed, spread, keep):
    """Per channel, the unused picks that could share the seed's source."""
    group = {picks.channel[seed]: [seed]}
    t = picks.time_s
    for channel in range(spread.shape[0]):
        if channel == picks.channel[seed]:
            continue
        window = spread[picks.channel[seed], channel] + 1e-3
        near = np.flatnonzero((picks.channel == channel) & ~used
                              & (np.abs(t - t[seed]) <= window))
        if near.size:
            group[channel] = list(near[np.argsort(np.abs(t[near] - t[seed]))][:keep])
    return group


def _earliest(picks, group):
    return [min(options, key=lambda i: picks.time_s[i]) for options in group.values()]


def _best_combination(picks, sigma, group, need, grid_times, grid_x, grid_y, model,
                      locator):
    """The combination of one pick per channel that locates, or None."""
    seed_channel = next(iter(group))
    others = [c for c in group if c != seed_channel]
    scored = []
    for choice in itertools.product(*[[None] + group[c] for c in others]):
        members = group[seed_channel] + [i for i in choice if i is not None]
        if len(members) < need:
            continue
        channels = picks.channel[members]
        weight = sigma[members] ** -2
        delay = picks.time_s[members][:, None] - grid_times[channels]
        t0 = (weight[:, None] * delay).sum(axis=0) / weight.sum()
        chi2 = (weight[:, None] * (delay - t0) ** 2).sum(axis=0)
        best = int(np.argmin(chi2))
        scored.append((-len(members), chi2[best], members, best))
    scored.sort(key=lambda item: (item[0], item[1]))
    for _, _, members, best in scored[:8]:
        solution = _least_squares(picks, sigma, members, model, grid_x[best], grid_y[best],
                                  grid_times[picks.channel[members], best])
        dof = len(members) - 3
        if solution is not None and (dof == 0 or solution[-1] <= stats.chi2.ppf(
                locator.confidence, dof)):
            return members, solution[:-1]
    return None


def _least_squares(picks, sigma, members, model, x0, y0, t_at_grid):
    channels = picks.channel[members]
    t_obs, s = picks.time_s[members], sigma[members]
    t0_start = float(np.average(t_obs - t_at_grid, weights=s ** -2))

    def residuals(u):
        return (t_obs - u[2] - model.times(u[0], u[1], channels)) / s

    def jacobian(u):
        _, grad = model.times(u[0], u[1], channels, gradient=True)
        return -np.column_stack([grad[:, 0], grad[:, 1], np.ones(len(members))]) / s[:, None]

    fit = optimize.least_squares(residuals, [x0, y0, t0_start], jac=jacobian, method="lm",
                                 x_scale=[1.0, 1.0, 1e-3])
    if not fit.success:
        return None
    chi2 = float(np.sum(fit.fun ** 2))
    dof = len(members) - 3
    try:
        covariance = np.linalg.inv(fit.jac.T @ fit.jac)
    except np.linalg.LinAlgError:
        return None
    if dof > 0:
        covariance *= max(1.0, chi2 / dof)
    residual_s = float(np.sqrt(np.mean((fit.fun * s) ** 2)))
    x, y, t0 = fit.x
    return (float(x), float(y), float(t0), float(np.sqrt(covariance[0, 0])),
            float(np.sqrt(covariance[1, 1])), residual_s, chi2)


def _explained_by_seafloor(picks, members, detections, later, medium, xyz, locator,
                           source_depth_m, located_only=False):
    """Whether every pick in ``members`` comes when a seafloor path of one
    earlier detection arrives at its hydrophone: for a located one, within
    ``multiple_tolerance_s`` of the predicted path; for one not located
    (unless ``located_only``), within the range of delays one such path can
    have after its pick on the same channel or, on a channel where it has
    none, after its earliest pick. (Loudness tells nothing here: at tens of
    metres the steep seafloor path can be louder than the grazing first
    arrival.)"""
    tolerance = locator.multiple_tolerance_s
    t = picks.time_s
    latest = t[members].max()
    for first, position in detections[::-1]:
        if latest - max(t[i] for i in first.values()) > later[..., 1].max() + tolerance:
            break  # detections are in time order: the rest are earlier still
        if position is None and located_only:
            continue
        explained = True
        for i in members:
            channel = picks.channel[i]
            if position is not None:
                x, y, t0 = position
                r = np.hypot(x - xyz[channel, 0], y - xyz[channel, 1])
                arrivals = t0 + water_leg_times(medium, r, xyz[channel, 2],
                                                locator.multiple_orders, source_depth_m)
                explained = np.min(np.abs(arrivals - t[i])) <= tolerance
            else:
                # From its own pick on this channel if it has one, else from its earliest.
                reference = (channel if channel in first
                             else min(first, key=lambda c: t[first[c]]))
                lo, hi = later[reference, channel].T
                delay = t[i] - t[first[reference]]
                explained = np.any((lo - tolerance <= delay) & (delay <= hi + tolerance))
            if not explained:
                break
        if explained:
            return True
    return False
