"""Where the crack went and how fast: the path measures of a run (``run.json``'s ``crack_path``).

The field specimens this floe imitates split along their symmetry line
``y = L/2``, from the notch tip across the ligament.  These numbers say how
closely a run's breaks follow it:

- ``fraction_in_band``: the share of breaks within ``band_m`` of the line
  (3 m on the 30 m floe: ``L/10``);
- ``reach_x_m``: the furthest ``x`` a break within the band reached;
- ``spread_m``: the RMS distance of the breaks from the line;
- ``speed_m_s``: the crack speed, as the median of distance over time between
  consecutive breaks less than ``max_gap_s`` (10 ms) apart; pairs broken in the
  same step have no measurable speed and are counted apart (``same_step_pairs``).

Pure numpy: it reads ``breaks.csv``'s columns, nothing of YADE. The speed is
:func:`icefrac_acoustics.crackfront.crack_speed`, where ``breaks.csv`` is
defined, so that the catalogue read from a record measures it the same way.
"""
import numpy as np

from icefrac_acoustics.crackfront import MAX_GAP_S, crack_speed


def path_measures(t_s, x_m, y_m, size_m, band_m=None, max_gap_s=MAX_GAP_S):
    """Path measures of breaks at times ``t_s`` (s, ascending) and midpoints ``x_m, y_m`` (m).

    ``band_m`` defaults to ``size_m / 10``.  Returns a dict of plain floats and
    ints (None where a measure has no data: no breaks, or no close pairs).
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t_s, x_m, y_m))
    if not (t.shape == x.shape == y.shape and t.ndim == 1):
        raise ValueError("t_s, x_m, y_m: must be 1-D arrays of one length")
    if np.any(np.diff(t) < 0):
        raise ValueError("t_s: breaks must be in time order")
    band = size_m / 10.0 if band_m is None else float(band_m)
    off = y - size_m / 2.0
    inside = np.abs(off) <= band
    out = {"breaks": int(t.size), "band_m": band,
           "fraction_in_band": float(inside.mean()) if t.size else None,
           "reach_x_m": float(x[inside].max()) if inside.any() else None,
           "spread_m": float(np.sqrt(np.mean(off**2))) if t.size else None}
    out.update(crack_speed(t, x, y, max_gap_s))
    return out


def run_measures(breaks, size_m, half_post_peak_time_s):
    """``crack_path`` of ``run.json``: the measures over the whole record and up
    to the 50 % post-peak point (``None`` there when the load never fell so far).
    """
    t, x, y = breaks["t_s"], breaks["x_m"], breaks["y_m"]
    record = {"whole_record": path_measures(t, x, y, size_m)}
    if half_post_peak_time_s is None:
        record["to_half_post_peak"] = None
    else:
        n = int(np.searchsorted(t, half_post_peak_time_s, side="right"))
        record["to_half_post_peak"] = dict(path_measures(t[:n], x[:n], y[:n], size_m),
                                           t_end_s=half_post_peak_time_s)
    return record

