"""Gutenberg–Richter statistics of a catalogue: completeness and b-value.

- Magnitudes are binned to ``bin_width`` (0.1), as the Aki–Utsu estimator
  assumes.
- **Magnitude of completeness** Mc by maximum curvature (Wiemer and Wyss
  2000, Bull. Seismol. Soc. Am. 90, 859–869): the bin of the non-cumulative
  frequency–magnitude distribution that holds the most events, plus the
  correction of Woessner and Wiemer (2005, Bull. Seismol. Soc. Am. 95,
  684–698), +0.2, against maximum curvature's known underestimate.
- **b-value** by maximum likelihood (Aki 1965, Bull. Earthq. Res. Inst. 43,
  237–239) with Utsu's (1965) correction for binning:
  b = log₁₀e / (⟨M⟩ − (Mc − ΔM/2)) over the events with M ≥ Mc.
- Its **interval**: the 2.5 and 97.5 percentiles of Mc and b estimated again
  on ``resamples`` bootstrap resamples of the events (seeded, so the same
  catalogue gives the same interval).

Fewer than ``min_events`` events at or above Mc, or magnitudes there that fill
fewer than three bins, give no b (None), and say so.
"""
from dataclasses import dataclass

import numpy as np

MC_METHOD = "maximum curvature + 0.2 (Wiemer and Wyss 2000; Woessner and Wiemer 2005)"
B_METHOD = "Aki–Utsu maximum likelihood, bootstrap 95 % interval"


@dataclass(frozen=True)
class GutenbergRichter:
    """Settings of the statistics.

    Parameters
    ----------
    bin_width : float
        Magnitude bin ΔM.
    mc_correction : float
        Added to the maximum-curvature Mc.
    min_events : int
        Events at or above Mc a b-value needs.
    resamples : int
        Bootstrap resamples for the interval.
    seed : int
        Of the bootstrap.
    """

    bin_width: float = 0.1
    mc_correction: float = 0.2
    min_events: int = 10
    resamples: int = 1000
    seed: int = 0

    def __post_init__(self):
        if not self.bin_width > 0:
            raise ValueError(f"GutenbergRichter.bin_width must be positive, got "
                             f"{self.bin_width!r}")
        for name in ("min_events", "resamples"):
            value = getattr(self, name)
            if int(value) != value or value < 2:
                raise ValueError(f"GutenbergRichter.{name} must be a whole number >= 2, "
                                 f"got {value!r}")


def binned(magnitudes, bin_width=0.1):
    """Magnitudes rounded to the nearest multiple of ``bin_width``."""
    return np.round(np.asarray(magnitudes, dtype=float) / bin_width) * bin_width


def completeness(magnitudes, settings=GutenbergRichter()):
    """Mc by maximum curvature plus the correction, or None for no events."""
    m = binned(magnitudes, settings.bin_width)
    m = m[np.isfinite(m)]
    if m.size == 0:
        return None
    values, counts = np.unique(np.round(m / settings.bin_width).astype(int), return_counts=True)
    return float(values[np.argmax(counts)] * settings.bin_width + settings.mc_correction)


def b_value(magnitudes, mc, settings=GutenbergRichter()):
    """Aki–Utsu b over the magnitudes at or above ``mc``, or None for fewer
    than ``settings.min_events`` of them, or when they fill fewer than three
    bins (b is then only the bin width's: all at Mc gives log₁₀e/(ΔM/2))."""
    m = binned(magnitudes, settings.bin_width)
    above = m[m >= mc - 1e-9]
    if above.size < settings.min_events or np.unique(above).size < 3:
        return None
    spread = above.mean() - (mc - settings.bin_width / 2.0)
    return float(np.log10(np.e) / spread) if spread > 0 else None


def statistics(magnitudes, settings=GutenbergRichter()):
    """``events``, ``mc``, ``b``, ``b_lo``, ``b_hi`` (and ``events_above_mc``,
    the methods, and ``note`` when there is no b) of a set of magnitudes."""
    m = np.asarray(magnitudes, dtype=float)
    m = m[np.isfinite(m)]
    mc = completeness(m, settings)
    out = {"events": int(m.size), "mc": mc, "b": None, "b_lo": None, "b_hi": None,
           "events_above_mc": 0, "mc_method": MC_METHOD, "b_method": B_METHOD}
    if mc is None:
        out["note"] = "no events"
        return out
    out["events_above_mc"] = int(np.count_nonzero(binned(m, settings.bin_width) >= mc - 1e-9))
    out["b"] = b_value(m, mc, settings)
    if out["b"] is None:
        spread = np.unique(binned(m, settings.bin_width)[binned(m, settings.bin_width)
                                                          >= mc - 1e-9]).size
        out["note"] = (f"{out['events_above_mc']} event(s) at or above Mc in {spread} bin(s): "
                       f"a b-value needs {settings.min_events} events in three bins or more")
        return out
    rng = np.random.default_rng(settings.seed)
    draws = []
    for _ in range(settings.resamples):
        sample = m[rng.integers(0, m.size, m.size)]
        b = b_value(sample, completeness(sample, settings), settings)
        if b is not None:
            draws.append(b)
    if draws:
        out["b_lo"], out["b_hi"] = (float(v) for v in np.percentile(draws, [2.5, 97.5]))
    return out


def sliding_b(times_s, magnitudes, events_per_window=50, step=10,
              settings=GutenbergRichter()):
    """b in windows of ``events_per_window`` consecutive events, moved by
    ``step``, above the whole catalogue's Mc (a window's own few events would
    not fix it): (median time s, b, b_lo, b_hi) per window, None where a
    window has too few events above Mc."""
    t = np.asarray(times_s, dtype=float)
    m = np.asarray(magnitudes, dtype=float)
    keep = np.isfinite(m)
    t, m = t[keep], m[keep]
    mc = completeness(m, settings)
    rows = []
    rng = np.random.default_rng(settings.seed)
    for start in range(0, max(t.size - events_per_window + 1, 0), step):
        part = m[start:start + events_per_window]
        b = b_value(part, mc, settings)
        lo = hi = None
        if b is not None:
            draws = [b_value(part[rng.integers(0, part.size, part.size)], mc, settings)
                     for _ in range(settings.resamples)]
            draws = [d for d in draws if d is not None]
            lo, hi = (float(v) for v in np.percentile(draws, [2.5, 97.5]))
        rows.append((float(np.median(t[start:start + events_per_window])), b, lo, hi))
    return rows


def loading_windows(history):
    """The three stretches of a loading (``history.csv`` as a dict with
    ``t_s`` and ``jack_force_n``): before the peak load, from it to where the
    load has fallen to half of it, and after; as (name, t_start, t_end), s.
    The last two are missing when the load never fell to half."""
    t, force = np.asarray(history["t_s"]), np.asarray(history["jack_force_n"])
    peak = int(np.argmax(force))
    windows = [("before_peak", float(t[0]), float(t[peak]))]
    after = np.flatnonzero(force[peak:] <= 0.5 * force[peak])
    if after.size:
        half = float(t[peak + after[0]])
        windows += [("peak_to_half_post_peak", float(t[peak]), half),
                    ("after_half_post_peak", half, float(t[-1]))]
    return windows


def windowed_statistics(times_s, magnitudes, windows, settings=GutenbergRichter()):
    """:func:`statistics` for each (name, t_start, t_end) of ``windows``
    (events with t_start < t ≤ t_end; the first window takes t = t_start too)."""
    t, m = np.asarray(times_s, dtype=float), np.asarray(magnitudes, dtype=float)
    out = {}
    for i, (name, lo, hi) in enumerate(windows):
        inside = ((t > lo) | ((t == lo) & (i == 0))) & (t <= hi)
        out[name] = dict(statistics(m[inside], settings), t_start_s=lo, t_end_s=hi)
    return out
