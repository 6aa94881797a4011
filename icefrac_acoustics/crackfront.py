"""The crack front read from the located jumps: where its tip was, and how fast it ran.

- **Tip**: at each located jump's origin time, the jump farthest from the
  notch tip of all located so far (a crack grows from the notch; jumps
  behind its tip, on its faces or on branches, do not move it back). Only
  jumps located to within ``max_sigma_m`` (√(sx² + sy²)) count, so that one
  badly placed jump does not run the tip ahead.
- **Speed**: :func:`crack_speed`, the median of distance over time between
  consecutive jumps less than 10 ms apart. It is defined here, on the
  columns of ``breaks.csv``, for both sides: the floe's ``run.json`` →
  ``crack_path`` gives it of the breaks (``icefloe.crackpath`` imports it),
  and the catalogue of the located jumps, so that the two compare.

The break log gives the same two (:func:`crack_front` on its breaks), and
:func:`compare_fronts` sets one against the other at the located jumps' times
(:func:`.compare.front_against_breaks`: the break log's tip of the points a
location finds, its speed of the midpoints).
"""
import numpy as np

FRONT_COLUMNS = ("t_s", "tip_x_m", "tip_y_m")
#: Consecutive jumps further apart in time than this belong to different
#: stretches of running crack, s.
MAX_GAP_S = 0.010
#: A located jump whose stated error √(sx² + sy²) is at most this moves the
#: tip, m: it is placed, where one with larger errors is only heard.
PLACED_SIGMA_M = 1.0


def crack_speed(t_s, x_m, y_m, max_gap_s=MAX_GAP_S):
    """Median and quartiles of distance / time between consecutive close jumps, m/s.

    Jumps at times ``t_s`` (s, ascending) and positions ``x_m, y_m`` (m).
    Pairs less than ``max_gap_s`` apart count; those broken in the same step
    (no time between them) are reported as ``same_step_pairs`` instead.
    Returns a dict of plain floats and ints (None where there is no pair).
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t_s, x_m, y_m))
    dt = np.diff(t)
    dist = np.hypot(np.diff(x), np.diff(y))
    close = dt < max_gap_s
    timed = close & (dt > 0)
    speeds = dist[timed] / dt[timed]
    q = np.percentile(speeds, [25, 50, 75]) if speeds.size else (None, None, None)
    return {"speed_m_s": _float(q[1]), "speed_q1_m_s": _float(q[0]),
            "speed_q3_m_s": _float(q[2]), "speed_pairs": int(timed.sum()),
            "same_step_pairs": int((close & (dt == 0)).sum()), "max_gap_s": max_gap_s}


def crack_front(t_s, x_m, y_m, origin_xy, sigma_m=None, max_sigma_m=PLACED_SIGMA_M):
    """Tip of the crack at each time of ``t_s`` (ascending), m.

    Parameters
    ----------
    t_s, x_m, y_m : array_like
        Jumps' times (s) and positions (m).
    origin_xy : (float, float)
        Where the crack starts: the notch tip, m.
    sigma_m : array_like or None
        Each jump's position error, m; jumps above ``max_sigma_m`` do not
        move the tip (None: all do).

    Returns
    -------
    dict of ndarrays
        :data:`FRONT_COLUMNS`, from the first jump that counts on.
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t_s, x_m, y_m))
    counts = np.ones(t.size, bool) if sigma_m is None else np.asarray(sigma_m) <= max_sigma_m
    reach = np.where(counts, np.hypot(x - origin_xy[0], y - origin_xy[1]), -np.inf)
    tip = np.zeros(t.size, dtype=int)
    for i in range(1, t.size):
        tip[i] = i if reach[i] > reach[tip[i - 1]] else tip[i - 1]
    started = np.isfinite(reach[tip])
    return {"t_s": t[started], "tip_x_m": x[tip[started]], "tip_y_m": y[tip[started]]}


def compare_fronts(front, true_front, speed, true_speed, tip_tolerance_m=1.5):
    """The located front against the break log's, JSON-ready.

    The tip error is the distance from each located tip to the break log's
    tip at the same time (its last row at or before it).
    """
    out = {"speed_m_s": speed.get("speed_m_s"), "true_speed_m_s": true_speed.get("speed_m_s"),
           "speed_ratio": None, "tip_error_m_median": None, "tip_error_m_p90": None,
           "tip_error_m_max": None, "tip_within_m": tip_tolerance_m, "tip_within_fraction": None}
    if out["speed_m_s"] and out["true_speed_m_s"]:
        out["speed_ratio"] = out["speed_m_s"] / out["true_speed_m_s"]
    t, tt = np.asarray(front["t_s"]), np.asarray(true_front["t_s"])
    row = np.searchsorted(tt, t, side="right") - 1
    ok = row >= 0
    if np.any(ok):
        error = np.hypot(np.asarray(front["tip_x_m"])[ok] - true_front["tip_x_m"][row[ok]],
                         np.asarray(front["tip_y_m"])[ok] - true_front["tip_y_m"][row[ok]])
        out.update({"tip_error_m_median": float(np.median(error)),
                    "tip_error_m_p90": float(np.percentile(error, 90)),
                    "tip_error_m_max": float(error.max()),
                    "tip_within_fraction": float(np.mean(error <= tip_tolerance_m))})
    return out


def _float(value):
    return None if value is None else float(value)
