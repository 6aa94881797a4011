"""A run's record: ``run.json`` from the run's start to its end, and ``history.csv``.

The one writer of both (docs/formats.md; their names, columns and reader are
:mod:`icefrac_acoustics.floerun`'s).  ``run.json`` is written when the run
starts (``"status": "running"``), again when the results are known, and last
when the run is complete; a stage that fails leaves ``"status": "failed"``
with a ``failure``: the stage and the reason.  Each write is an atomic
rename, so the file is always whole.
"""
import contextlib
import ctypes
import datetime
from importlib import metadata
import json
import os
import platform
import resource
import sys
import time

import numpy as np

from icefrac_acoustics.floerun import (BREAKS_FILE, HISTORY_COLUMNS, HISTORY_FILE, RUN_FILE,
                                       json_default)
from icefrac_acoustics.libraries import loaded_libraries

from . import __version__, crackpath
from . import model as floe_model


def blas():
    """The BLAS this process runs, with the kernels OpenBLAS chose for the
    processor ("OpenBLAS 0.3.21 … Haswell …"): the time step's last bits
    follow them (docs/floe.md, "The same seed, the same events"). None when
    the BLAS is not an OpenBLAS found in the process's memory map."""
    try:
        library = ctypes.CDLL(loaded_libraries(r"/libopenblas")[0])
        library.openblas_get_config.restype = ctypes.c_char_p
        return library.openblas_get_config().decode()
    except (OSError, IndexError, AttributeError):
        return None


def versions():
    """Versions of the software a run used."""
    import scipy
    # from its metadata: importing matplotlib costs a tenth of a second of
    # every study run's start, which draws no figure
    out = {"icefloe": __version__, "python": sys.version.split()[0], "numpy": np.__version__,
           "scipy": scipy.__version__, "matplotlib": metadata.version("matplotlib"),
           "blas": blas(), "platform": platform.platform()}
    try:
        import yade.config
        out["yade"] = yade.config.version
    except ImportError:
        out["yade"] = None
    return out


class History:
    """``history.csv``, a row per servo update; values written with ``repr``,
    so a seed gives the same bytes every time."""

    def __init__(self, path):
        self._file = open(path, "w")
        self._file.write(",".join(HISTORY_COLUMNS) + "\n")

    def row(self, t, force, cod, cmod, broken, target, stroke):
        """One row: time (s), jack force (N), COD, CMOD (m), breaks so far,
        the COD ramp's value and the stroke (m)."""
        self._file.write(f"{t!r},{force!r},{cod!r},{cmod!r},{broken},{target!r},{stroke!r}\n")

    def flush(self):
        self._file.flush()

    def close(self):
        self._file.close()


class RunRecord:
    """The record of one run of ``spec`` on ``model`` (made in ``model_s`` s)."""

    def __init__(self, spec, model, model_s):
        self.spec = spec
        self.path = os.path.join(spec.out, RUN_FILE)
        self.breaks_path = os.path.join(spec.out, BREAKS_FILE)
        self.history_path = os.path.join(spec.out, HISTORY_FILE)
        self.stages = {"model_s": model_s}
        self._start = time.perf_counter() - model_s   # the run's clock, its model included
        self.info = {
            "parameters": spec.as_dict(), "seed": spec.seed,
            "hydrophone_xyz_m": list(spec.hydrophone), "ice_thickness_m": spec.thickness,
            "ice_density_kg_m3": spec.density, "floe_size_m": spec.size, "notch_m": spec.notch,
            "notch_tip_m": list(model.tip), "versions": versions(),
            "model": floe_model.summary(model), "stages_s": self.stages,
            "damping": {"local": spec.damping, "viscous_time_s": spec.viscous_time,
                        "viscous_ratio_highest_mode":
                            0.5 * model.omega_max * spec.viscous_time},
            "host": platform.node(), "started_utc": _utc_now(), "status": "running"}

    def start(self):
        """Make the output folder and write ``run.json`` as running."""
        os.makedirs(self.spec.out, exist_ok=True)
        self.write()

    def history(self):
        """A :class:`History` writing the run's ``history.csv``."""
        return History(self.history_path)

    @contextlib.contextmanager
    def stage(self, name):
        """Time the stage ``name`` into ``stages_s``; if it raises anything
        (an error, Ctrl-C, an exit), record the run as failed in it."""
        t0 = time.perf_counter()
        try:
            yield
        except BaseException as error:
            self.fail(name, error)
            raise
        self.stages[f"{name}_s"] = time.perf_counter() - t0

    def fail(self, stage, error):
        """``"status": "failed"``, with the stage and what went wrong."""
        reason = str(error) or type(error).__name__
        if isinstance(error, KeyboardInterrupt):
            reason = "interrupted"
        elif not isinstance(error, (ValueError, SystemExit)):
            reason = f"{type(error).__name__}: {reason}"
        self.info.update(status="failed", failure={"stage": stage, "reason": reason},
                         finished_utc=_utc_now(), peak_memory_mib=_peak_memory_mib())
        self.write()

    def results(self, loop, breaks, history):
        """Put the time loop's counts (``loop``, :func:`icefloe.loop.simulate`'s)
        and what the logs say into ``run.json``; return the ``results``."""
        results = load_results(history)
        results.update({"breaks": loop["broken_links"], "steps": loop["steps"],
                        "steps_per_s": loop["steps"] / loop["wall_s"],
                        "yade_step_s": loop["yade_step_s"], "engines_s": loop["engines_s"],
                        "engines_percent_of_yade":
                            100.0 * loop["engines_s"] / loop["yade_step_s"],
                        "break_scans": loop["break_scans"],
                        "servo_max_rel_error_before_peak":
                            servo_error(history, results["peak_time_s"])})
        self.info["results"] = results
        self.info["energy"] = loop["energy"]
        self.info["crack_path"] = crackpath.run_measures(breaks, self.spec.size,
                                                         results["half_post_peak_time_s"])
        self.write()
        return results

    def finish(self, acoustics):
        """The run is complete: its ``acoustics`` status, the wall time, the memory."""
        self.info["acoustics"] = acoustics
        self.stages["run_s"] = time.perf_counter() - self._start
        self.info.update(finished_utc=_utc_now(), peak_memory_mib=_peak_memory_mib(),
                         status="complete")
        self.write()

    def write(self):
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(self.info, f, indent=2, default=json_default)
        os.replace(tmp, self.path)


def load_results(history):
    """Peak load, its time, and the time the load fell to half of it after the peak."""
    t, force = history["t_s"], history["jack_force_n"]
    ipk = int(np.argmax(force))
    after = np.flatnonzero(force[ipk:] <= 0.5 * force[ipk])
    t50 = float(t[ipk + after[0]]) if after.size else None
    return {"peak_load_n": float(force[ipk]), "peak_time_s": float(t[ipk]),
            "half_post_peak_time_s": t50}


def servo_error(history, t_end):
    """Largest |COD − ramp| over (0.1 t_end, t_end], relative to the ramp
    there; None when no servo update lies in that window (a run that peaks
    within its first updates, such as a run of a few steps)."""
    t, cod, goal = history["t_s"], history["cod_m"], history["cod_target_m"]
    window = (t > 0.1 * t_end) & (t <= t_end)
    if not window.any():
        return None
    return float(np.max(np.abs(cod[window] - goal[window]) / goal[window]))


def _utc_now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _peak_memory_mib():
    """The process's largest resident set so far, MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
