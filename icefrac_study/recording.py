"""The records of many floe runs at one set of hydrophones, the field computed once.

An identification synthesises hundreds of records at the same hydrophones in
the same stack; only the crack jumps and the crack speed change from run to
run. The field of a unit monopole (one wavenumber kernel per hydrophone depth,
and its range grid) depends on neither, so a :class:`Recorder` keeps it from
record to record (``synthesize``'s ``fields``), made for the largest range any
jump of the floe can have, and :func:`recorder` keeps one Recorder per setup in
each worker process.
"""
from dataclasses import dataclass
import functools
import warnings

import numpy as np

from icefrac_acoustics import synthesize, validate_breaks
from icefrac_acoustics.hydrophones import hydrophone_array


@dataclass(frozen=True)
class Listening:
    """Where and how a record is taken: the ``medium``, the hydrophones
    (tuple of (x, y, z) tuples, m), the sampling rate (Hz), the record's
    length (s, from t = 0), the field ``model``, each jump's ``window_s`` and
    ``max_range_m``, the largest horizontal distance from a jump to a
    hydrophone (m)."""

    medium: object
    hydrophones_xyz_m: tuple
    fs_hz: float
    duration_s: float
    max_range_m: float
    model: str = "exact"
    window_s: float = 0.2


class Recorder:
    """Records at one :class:`Listening`, its fields made once."""

    def __init__(self, listening):
        self.listening = listening
        self.hydrophones, _ = hydrophone_array(listening.hydrophones_xyz_m)
        self.fields = {}

    def record(self, events, source):
        """The pressure of the crack jumps ``events`` (a ``breaks.csv`` table)
        radiated as ``source`` (:class:`icefrac_acoustics.CrackSource`):
        a :class:`Record` of (channels, samples). Jumps at or after the
        record's end, or farther from a hydrophone than the field was made
        for, are refused."""
        table = validate_breaks(events)
        r = np.hypot(self.hydrophones[:, :1] - table["x_m"], self.hydrophones[:, 1:2] - table["y_m"])
        if r.size and r.max() > self.listening.max_range_m:
            raise ValueError(f"a crack jump {r.max():.3g} m from a hydrophone, beyond the "
                             f"{self.listening.max_range_m:.3g} m the field was made for")
        with warnings.catch_warnings():
            # windows that run past the record's end are cut, and counted in the meta
            warnings.simplefilter("ignore")
            record = synthesize(table, self.listening.medium, self.hydrophones,
                                fs_hz=self.listening.fs_hz, duration_s=self.listening.duration_s,
                                model=self.listening.model, source=source,
                                window_s=self.listening.window_s, progress=False,
                                fields=self.fields, max_range_m=self.listening.max_range_m)
        record.meta["transfer_function_reused"] = record.meta["fields_reused"] > 0
        return record


@functools.lru_cache(maxsize=4)
def recorder(listening):
    """The :class:`Recorder` of ``listening``, made on first use in this process
    (a Dask worker keeps its recorders from task to task)."""
    return Recorder(listening)


def farthest_range_m(size_m, hydrophones_xyz_m):
    """The largest horizontal distance from a point of a floe of side
    ``size_m`` (its corners) to any of the hydrophones, m."""
    corners = np.array([[0.0, 0.0], [size_m, 0.0], [0.0, size_m], [size_m, size_m]])
    xy = np.asarray(hydrophones_xyz_m, dtype=float)[:, :2]
    return float(np.max(np.hypot(*(xy[:, None, :] - corners[None]).transpose(2, 0, 1))))
