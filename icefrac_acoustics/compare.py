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
from scipy import optimize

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


def summary(located, breaks, matches, unlocated_s=(), burst_gap_s=0.01, travel_s=0.02):
    """Counts and error quartiles of a comparison, as a JSON-ready dict.

    A burst counts as detected when a located jump was matched in it, or a
    detection not located (its first pick at one of ``unlocated_s``) came
    between the burst's first jump and ``travel_s`` after its last (the
    longest first-arrival time over the array).
    """
    n_true, n_located = breaks["t_s"].size, np.asarray(located["t0_s"]).size
    burst = bursts(breaks["t_s"], burst_gap_s)
    n_bursts = int(burst.max()) + 1 if burst.size else 0
    matched_bursts = np.unique(burst[matches["break_index"]])
    heard = set(matched_bursts.tolist())
    for b in range(n_bursts):
        times = breaks["t_s"][burst == b]
        if any(times[0] <= t <= times[-1] + travel_s for t in unlocated_s):
            heard.add(b)

    def quartiles(values):
        return ([float(v) for v in np.percentile(values, [25, 50, 75])]
                if values.size else None)

    return {
        "jumps": int(n_true), "located": int(n_located),
        "matched": int(matches["break_index"].size),
        "fraction_of_jumps_located": matches["break_index"].size / n_true if n_true else None,
        "located_without_a_true_jump": int(n_located - matches["break_index"].size),
        "bursts": n_bursts, "burst_gap_s": burst_gap_s,
        "bursts_with_a_located_jump": int(matched_bursts.size),
        "bursts_detected": len(heard),
        "error_m_quartiles": quartiles(matches["error_m"]),
        "error_to_start_m_quartiles": quartiles(matches["error_start_m"]),
        "dt_s_quartiles": quartiles(matches["dt_s"]),
    }
