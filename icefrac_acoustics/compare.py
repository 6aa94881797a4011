"""Located crack jumps against the true ones of ``breaks.csv``.

Each located jump is paired with at most one true jump and each true jump
with at most one located one, so that the sum of their time differences is
least (the assignment problem) among pairs closer in time than ``max_dt_s``;
the location error is then the distance from the located position to the true
jump's link midpoint (``x_m, y_m``) and to its start (the midpoint less half
its length along its direction, where its crack front, and its sound, began).
Bursts, jumps following each other within ``burst_gap_s``, are counted too: a
burst's jumps overlap in every record and at most a few of them can be told
apart.
"""
import numpy as np
from scipy import optimize, signal, stats

from .crackfront import compare_fronts, crack_front, crack_speed
from .events import jump_directions


def match_breaks(located, breaks, max_dt_s=2e-3):
    """Pair located jumps with true ones; see the module docstring.

    Parameters
    ----------
    located : mapping
        With ``t0_s``, ``x_m``, ``y_m`` arrays (as :func:`.locate.locate` gives).
    breaks : mapping
        A validated crack-jump table (:func:`.events.read_breaks`).
    max_dt_s : float
        Largest origin-time difference of a pair, s.

    Returns
    -------
    dict of ndarrays
        ``located_index``, ``break_index``, ``dt_s`` (located − true),
        ``error_m`` (to the midpoint), ``error_start_m`` (to the start).
    """
    t_loc, t_true = np.asarray(located["t0_s"]), np.asarray(breaks["t_s"])
    empty = {"located_index": np.empty(0, int), "break_index": np.empty(0, int),
             "dt_s": np.empty(0), "error_m": np.empty(0), "error_start_m": np.empty(0)}
    if not (t_loc.size and t_true.size):
        return empty
    gap = np.abs(t_loc[:, None] - t_true[None, :])
    cost = np.where(gap <= max_dt_s, gap, 1e6 * max_dt_s)
    rows, cols = optimize.linear_sum_assignment(cost)
    keep = gap[rows, cols] <= max_dt_s
    rows, cols = rows[keep], cols[keep]
    order = np.argsort(rows)
    rows, cols = rows[order], cols[order]
    tx, ty = jump_directions(breaks)
    half = 0.5 * breaks["length_m"][cols]
    x, y = np.asarray(located["x_m"])[rows], np.asarray(located["y_m"])[rows]
    return {"located_index": rows, "break_index": cols, "dt_s": t_loc[rows] - t_true[cols],
            "error_m": np.hypot(x - breaks["x_m"][cols], y - breaks["y_m"][cols]),
            "error_start_m": np.hypot(x - (breaks["x_m"][cols] - half * tx[cols]),
                                      y - (breaks["y_m"][cols] - half * ty[cols]))}


def error_to_first_sound(located, breaks, matches, medium):
    """Distance (m) from each matched located jump (``matches`` of
    :func:`match_breaks`) to where the synthetic source's first sound seems
    to come from: (α₁/c)·L/2 behind the link midpoint along the jump.  The
    source (the paper's eq. 8) delays a jump's sound by L cos Φ/2c against
    its midpoint with the water's speed c, which a first arrival through the
    ice, with slowness about 1/α₁, reads as a source shifted so."""
    j, i = matches["break_index"], matches["located_index"]
    tx, ty = jump_directions(breaks)
    behind = 0.5 * breaks["length_m"][j] * medium.ice.speed_m_s / medium.water.speed_m_s
    return np.hypot(np.asarray(located["x_m"])[i] - (breaks["x_m"][j] - behind * tx[j]),
                    np.asarray(located["y_m"])[i] - (breaks["y_m"][j] - behind * ty[j]))


def bursts(times_s, burst_gap_s=0.01):
    """Burst number of each jump: a new burst starts after a gap > ``burst_gap_s``."""
    times_s = np.asarray(times_s)
    return np.concatenate([[0], np.cumsum(np.diff(times_s) > burst_gap_s)]).astype(int) \
        if times_s.size else np.empty(0, int)


def first_sound_points(breaks, medium):
    """(x, y) of where each jump's synthetic first sound seems to come from,
    m (see :func:`error_to_first_sound`)."""
    tx, ty = jump_directions(breaks)
    behind = 0.5 * breaks["length_m"] * medium.ice.speed_m_s / medium.water.speed_m_s
    return breaks["x_m"] - behind * tx, breaks["y_m"] - behind * ty


def front_against_breaks(front, speed, breaks, medium, origin_xy):
    """A located crack front (:func:`.crackfront.crack_front`) and its speed
    (:func:`.crackfront.crack_speed`) against the break log's
    (:func:`.crackfront.compare_fronts`). A located jump is where its first
    sound comes from, not its midpoint (:func:`error_to_first_sound`), so
    the break log's tip is that of the same points, (α₁/c)·L/2 behind the
    midpoints; its speed is the floe's own, of the midpoints (``run.json``
    → ``crack_path``)."""
    true_front = crack_front(breaks["t_s"], *first_sound_points(breaks, medium), origin_xy)
    return compare_fronts(front, true_front, speed,
                          crack_speed(breaks["t_s"], breaks["x_m"], breaks["y_m"]))


def jump_snr_db(breaks, medium, hydrophones_xyz_m, noise_pa2, fs_hz=20000.0,
                source=None, picker=None, spacing_s=0.25):
    """How loud each jump is alone at each hydrophone, as the picker would
    measure it: the peak STA in the two STA windows after its first arrival
    (from its first-sound point) over the channel's noise level, dB.

    The jumps are synthesised again ``spacing_s`` apart, so that none is
    heard in another's sound. Returns (jumps, channels).
    """
    from .detect import Picker, short_term_average
    from .source import CrackSource
    from .synthesis import synthesize
    from .traveltime import first_arrival

    picker = picker or Picker()
    source = source or CrackSource()
    xyz = np.atleast_2d(np.asarray(hydrophones_xyz_m, dtype=float))
    n = breaks["t_s"].size
    alone = dict(breaks, t_s=spacing_s * (np.arange(n) + 0.2))
    record = synthesize(alone, medium, xyz, fs_hz=fs_hz, source=source, progress=False)
    filtered = signal.sosfilt(picker.band(fs_hz), record.channels, axis=1)
    x, y = first_sound_points(breaks, medium)
    n_sta = picker.windows(fs_hz)[0]
    snr = np.empty((n, xyz.shape[0]))
    for c, channel in enumerate(filtered):
        sta = short_term_average(channel, fs_hz, picker.sta_s)
        arrival, _ = first_arrival(medium, np.hypot(x - xyz[c, 0], y - xyz[c, 1]), xyz[c, 2])
        at = np.round((alone["t_s"] + arrival) * fs_hz).astype(int) + n_sta
        peak = np.array([sta[i:i + 2 * n_sta + 1].max() for i in at])
        snr[:, c] = 10 * np.log10(np.maximum(peak, 1e-300) / noise_pa2[c])
    return snr


def catalogue_comparison(located, breaks, medium, snr_db=None, burst_gap_s=0.01,
                         max_dt_s=2e-3, well_heard=(4, 10.0), unlocated_s=(), travel_s=0.03):
    """A catalogue set against the true jumps, counted by what a record can tell apart.

    Jumps closer in time than ``burst_gap_s`` (a burst) overlap in every
    record, and a jump's onset in the sound of another is lost: each burst
    counts as one event. A located event is in a burst when its origin time
    lies within ``max_dt_s`` (or three times its standard error ``st0_s``,
    if more) of the burst's first and last jumps; the first
    located event in a burst is its location, any more are more of its
    jumps told apart (up to its number of jumps) or else false; a located
    event in no burst is false. Errors are to the first-sound point
    (:func:`first_sound_points`) of the jump paired with the event by
    :func:`match_breaks`, or else of the burst's jump nearest in time.
    A burst is detected when it is located or a detection not located
    (its first pick at one of ``unlocated_s``) comes between its first jump
    and ``travel_s`` after its last (the longest first-arrival time over the
    array). With ``snr_db`` (:func:`jump_snr_db`), the same for the
    well-heard bursts: those with a jump heard alone on at least
    ``well_heard[0]`` channels at ``well_heard[1]`` dB or more.

    Returns a JSON-ready dict.
    """
    t_loc = np.asarray(located["t0_s"])
    burst = bursts(breaks["t_s"], burst_gap_s)
    n_bursts = int(burst.max()) + 1 if burst.size else 0
    first = np.array([breaks["t_s"][burst == b].min() for b in range(n_bursts)])
    last = np.array([breaks["t_s"][burst == b].max() for b in range(n_bursts)])
    # An origin time is as uncertain as its standard error says (far from a
    # line of hydrophones, time trades off with range).
    slack = np.maximum(max_dt_s, 3 * np.asarray(located.get("st0_s", np.zeros(t_loc.size))))
    inside = (t_loc[:, None] >= first[None, :] - slack[:, None]) & \
        (t_loc[:, None] <= last[None, :] + slack[:, None])
    # each event's first burst, -1 for none (all of them when nothing broke)
    of_burst = (np.where(inside.any(axis=1), np.argmax(inside, axis=1), -1) if n_bursts
                else np.full(t_loc.size, -1))
    size = np.bincount(burst, minlength=n_bursts)
    false = of_burst < 0
    for b in range(n_bursts):
        mine = np.flatnonzero(of_burst == b)
        false[mine[size[b]:]] = True
    matches = match_breaks(located, breaks, max_dt_s)
    jump = np.full(t_loc.size, -1)
    jump[matches["located_index"]] = matches["break_index"]
    for i in np.flatnonzero((jump < 0) & ~false):
        members = np.flatnonzero(burst == of_burst[i])
        jump[i] = members[np.argmin(np.abs(breaks["t_s"][members] - t_loc[i]))]
    good = np.flatnonzero(~false)
    x, y = first_sound_points(breaks, medium)
    error = np.full(t_loc.size, np.nan)
    error[good] = np.hypot(np.asarray(located["x_m"])[good] - x[jump[good]],
                           np.asarray(located["y_m"])[good] - y[jump[good]])
    covered = _in_ellipse(located, good, x[jump[good]], y[jump[good]])
    primary = np.full(n_bursts, -1)
    for i in good[::-1]:
        primary[of_burst[i]] = i

    heard = primary >= 0
    for t in np.asarray(unlocated_s, dtype=float):
        heard |= (t >= first) & (t <= last + travel_s)

    def part(selected):
        chosen = primary[selected]
        e = error[chosen[chosen >= 0]]
        return {"bursts": int(selected.size), "located": int(np.count_nonzero(chosen >= 0)),
                "detected": int(np.count_nonzero(heard[selected])),
                "fraction_located": (float(np.mean(chosen >= 0)) if selected.size else None),
                "error_m_median": float(np.median(e)) if e.size else None,
                "error_m_p90": float(np.percentile(e, 90)) if e.size else None,
                "within_1m": float(np.mean(e <= 1.0)) if e.size else None}

    result = {"jumps": int(breaks["t_s"].size), "bursts": n_bursts, "burst_gap_s": burst_gap_s,
              "jumps_hidden_in_bursts": int(breaks["t_s"].size - n_bursts),
              "located_events": int(t_loc.size), "false_events": int(false.sum()),
              "false_fraction": float(false.mean()) if t_loc.size else None,
              "extra_jumps_told_apart": int(good.size - np.count_nonzero(primary >= 0)),
              "in_95_ellipse": float(covered.mean()) if covered.size else None,
              "all": part(np.arange(n_bursts))}
    if snr_db is not None:
        channels, level = well_heard
        heard_jump = (snr_db >= level).sum(axis=1) >= channels
        result["well_heard"] = dict(part(np.unique(burst[heard_jump])),
                                    channels=channels, snr_db=level)
    return result


def _in_ellipse(located, rows, x, y, level=0.95):
    """Whether (x, y) lies in each row's error ellipse at ``level``."""
    dx, dy = np.asarray(located["x_m"])[rows] - x, np.asarray(located["y_m"])[rows] - y
    sxx, syy = np.asarray(located["sx_m"])[rows] ** 2, np.asarray(located["sy_m"])[rows] ** 2
    sxy = np.asarray(located["cov_xy_m2"])[rows]
    det = sxx * syy - sxy ** 2
    d2 = (syy * dx ** 2 - 2 * sxy * dx * dy + sxx * dy ** 2) / det
    return d2 <= stats.chi2.ppf(level, 2)
