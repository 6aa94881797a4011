"""The acoustic-emission catalogue of a record: every located jump, its size, the
Gutenberg–Richter statistics, the crack front, and, with the break log, what
broke set beside what was heard.

A jump located from three picks (three hydrophones: no time is left to
check its place with) is kept only where its hydrophones' sizes agree as
one jump's do (:class:`.sizes.SizeModel` ``max_scatter_log10``); one whose
do not is let go as a detection not located, with that reason.

:func:`catalogue` computes it all and writes nothing; :func:`.output.write_catalogue`
writes it (``catalogue.csv``, ``unlocated.csv``, ``crack_front.csv``,
``locate.json``, figures).
"""
from dataclasses import asdict, dataclass, field
import time

import numpy as np

from .compare import catalogue_comparison, front_against_breaks
from .crackfront import crack_front, crack_speed
from .detect import CATALOGUE_PICKER
from .gutenberg import (GutenbergRichter, loading_windows, sliding_b, statistics,
                        windowed_statistics)
from .locate import LOCATED_COLUMNS, Locator, locate
from .sizes import SIZE_COLUMNS, SizeModel, event_sizes, magnitude_of_breaks, station_corrections

CATALOGUE_COLUMNS = LOCATED_COLUMNS + SIZE_COLUMNS


@dataclass
class Catalogue:
    """What :func:`catalogue` found.

    Attributes
    ----------
    events : dict of ndarrays
        :data:`CATALOGUE_COLUMNS`, one entry per located jump.
    location : Location
        The location (:func:`.locate.locate`), with its unlocated detections.
    front : dict of ndarrays
        The crack tip against time (:data:`.crackfront.FRONT_COLUMNS`).
    summary : dict
        ``statistics``, ``crack_front``, and with the break log the
        ``comparison_with_breaks``: the JSON of ``locate.json``.
    plot : dict
        What the figures need (magnitudes, sliding b, the load history).
    """

    events: dict
    location: object
    front: dict
    summary: dict = field(default_factory=dict)
    plot: dict = field(default_factory=dict)


def catalogue(record, medium, region=None, breaks=None, history=None, notch_tip_xy=None,
              picker=CATALOGUE_PICKER, locator=Locator(), sizes=SizeModel(),
              gutenberg=GutenbergRichter(), snr_db=None, progress=True, source_depth_m=None):
    """Locate, size and count the crack jumps of a multichannel record.

    Parameters
    ----------
    record : Record
        With ``hydrophones_xyz_m``.
    medium : Medium
    region : (x_min, x_max, y_min, y_max) or None
        Where jumps can be, m (see :func:`.locate.locate`).
    breaks : mapping or None
        The true jumps (``breaks.csv``): their statistics, front and the
        comparison are added.
    history : mapping or None
        The run's ``history.csv`` (``t_s``, ``jack_force_n``): the statistics
        are given also before the peak load, to 50 % post-peak and after.
    notch_tip_xy : (float, float) or None
        Where the crack starts, m; None: the first located jump.
    picker, locator, sizes, gutenberg :
        Settings (:class:`.detect.Picker`, :class:`.locate.Locator`,
        :class:`.sizes.SizeModel`, :class:`.gutenberg.GutenbergRichter`).
    snr_db : ndarray or None
        (jumps, channels) loudness of each true jump alone
        (:func:`.compare.jump_snr_db`), for the comparison's well-heard part.

    Returns
    -------
    Catalogue

    Raises
    ------
    ValueError
        When no jump is located: there is no catalogue to make.
    """
    location = locate(record, medium, region=region, picker=picker, locator=locator,
                      source_depth_m=source_depth_m, progress=progress,
                      jump_length_m=sizes.jump_length_m, source=sizes.source)
    clock = time.perf_counter()
    if location.located["t0_s"].size:
        columns, log_sizes = event_sizes(record, location, medium, sizes, picker,
                                         source_depth_m, return_channels=True)
        location, columns, log_sizes = _amplitudes_checked(location, columns, log_sizes,
                                                           sizes.max_scatter_log10)
    located = location.located
    if located["t0_s"].size == 0:
        raise ValueError(f"no crack jump located ({len(location.picks)} picks, "
                         f"{location.meta['unlocated']} detection(s) not located): there is "
                         "no catalogue to make")
    events = dict(located, **columns)
    sizes_s = time.perf_counter() - clock
    windows = loading_windows(history) if history is not None else None
    stats = _statistics(located["t0_s"], events["magnitude"], windows, gutenberg)
    origin = (tuple(notch_tip_xy) if notch_tip_xy is not None
              else (float(located["x_m"][0]), float(located["y_m"][0])))
    front = crack_front(located["t0_s"], located["x_m"], located["y_m"], origin,
                        np.hypot(located["sx_m"], located["sy_m"]))
    speed = crack_speed(located["t0_s"], located["x_m"], located["y_m"])
    front_summary = dict(speed, origin_m=list(origin), tip_rows=int(front["t_s"].size))
    summary = {"statistics": {"record": stats}, "crack_front": front_summary,
               "station_corrections_log10": [None if not np.isfinite(c) else float(c)
                                             for c in station_corrections(log_sizes)]}
    plot = {"magnitudes": events["magnitude"], "stats": stats,
            "b_rows": sliding_b(located["t0_s"], events["magnitude"], settings=gutenberg),
            "history": history, "windows": windows}
    if breaks is not None:
        true_magnitudes = magnitude_of_breaks(breaks, medium)
        true_stats = _statistics(breaks["t_s"], true_magnitudes, windows, gutenberg)
        summary["statistics"]["breaks"] = true_stats
        front_summary["against_breaks"] = front_against_breaks(front, speed, breaks, medium,
                                                               origin)
        summary["comparison_with_breaks"] = catalogue_comparison(
            located, breaks, medium, snr_db, unlocated_s=location.unlocated["t_first_s"])
        plot.update(true_magnitudes=true_magnitudes, true_stats=true_stats,
                    true_b_rows=sliding_b(breaks["t_s"], true_magnitudes, settings=gutenberg))
    summary["settings"] = {"picker": asdict(picker), "locator": asdict(locator),
                           "sizes": {"jump_length_m": sizes.jump_length_m,
                                     "crack_speed_m_s": sizes.source.crack_speed_m_s,
                                     "window_s": sizes.window_s, "lead_s": sizes.lead_s,
                                     "max_scatter_log10": sizes.max_scatter_log10,
                                     "magnitude": "Mw = (2/3)(log10 M0 - 9.1), "
                                                  "M0 = rho1 alpha1^2 H1 L D0 (N m)",
                                     "source_level": "peak free-field pressure at 1 m in the "
                                                     "picker's band, dB re 1 uPa at 1 m"},
                           "gutenberg_richter": asdict(gutenberg)}
    location.meta["timings_s"]["sizes"] = sizes_s
    return Catalogue(events=events, location=location, front=front, summary=summary, plot=plot)


def _amplitudes_checked(location, columns, log_sizes, limit):
    """The location, sizes and channels' sizes without the jumps located
    from three picks whose amplitudes disagree by more than ``limit``
    (log₁₀; see :class:`.sizes.SizeModel`), let go with that reason."""
    if limit is None:
        return location, columns, log_sizes
    scatter = columns["size_scatter_log10"]
    doubtful = (location.located["channels"] <= 3) & (scatter > limit)
    if not doubtful.any():
        return location, columns, log_sizes
    reasons = [f"its amplitudes on {n} channels disagree by {value:.2f} in log10 L*D0, more "
               f"than one jump's ({limit:g}); three picks leave no time to check its place with"
               for n, value in zip(location.located["channels"][doubtful], scatter[doubtful])]
    return (location.without(doubtful, reasons),
            {name: values[~doubtful] for name, values in columns.items()}, log_sizes[~doubtful])


def _statistics(times_s, magnitudes, windows, settings):
    out = statistics(magnitudes, settings)
    if windows is not None:
        out["windows"] = windowed_statistics(times_s, magnitudes, windows, settings)
    return out
