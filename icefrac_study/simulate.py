"""The simulations of an identification: every grid point × seed × observed test as
one floe run on the study runner, its record and features made on the worker.

A grid point is a link strength ft (``strength``, Pa) and a minimum particle
distance (``lmin``, m); everything else is FloeSpec's default, so
``lmax = 2 lmin`` and the particle count follows the spacing. Each run takes
the observed test's geometry and loading (side, notch, thickness, COD rate,
duration) and is written without its own acoustics; on the worker,
:class:`RecordAndFeatures` then synthesises its record at the observation's
hydrophones and sampling rate (:mod:`.recording`, the field made once per
worker and reused) and writes the record's features into ``features.json``.

Every record of an identification, simulated or synthetic, radiates from one
crack source, :data:`SOURCE`.
"""
from dataclasses import dataclass
import itertools
import json
import os
import pathlib
import re
import time

import numpy as np

from icefrac_acoustics import CrackSource, read_breaks
from icefrac_acoustics.floerun import completion, read_run_json

from .features import channel_features
from .observation import Setup
from .recording import Listening, farthest_range_m, recorder

FEATURES_FILE = "features.json"
#: What :class:`RecordAndFeatures` writes; a features.json of another version is made again.
FEATURES_VERSION = 2
#: The crack source of every record of an identification: the field records'
#: 430 m/s (Xie 1994), one speed for all.  The speed a floe run measures
#: (run.json, what ``synth`` uses) comes, in the small floes an identification
#: runs, from a few dozen pairs of breaks and scatters threefold between seeds
#: (130–650 m/s among the 8 m floes of tests/study/test_identify.py); it enters
#: a jump's pressure squared and its spectrum's corner, and the misfit would
#: read that scatter as a difference in the ice (there, chi² 27 over 10
#: terms and ft 29 % off with each run's own speed, 2.9 and 14 % with this).
SOURCE = CrackSource()
#: The parameters identified: the links' mean strength ft (Pa) and lmin (m).
PARAMETERS = ("strength", "lmin")
#: What the runs' ``run.json`` ``model`` says of the particle system, kept in features.json.
MODEL_KEYS = ("micro_fracture_energy_j_m2", "mean_spacing_m", "mean_link_length_m",
              "link_ductility", "particles", "links")


@dataclass(frozen=True)
class Grid:
    """The parameters tried: ``strength_pa`` and ``lmin_m``, increasing arrays."""

    strength_pa: np.ndarray
    lmin_m: np.ndarray

    @property
    def points(self):
        """Every (strength, lmin) pair, strength varying slowest."""
        return list(itertools.product(self.strength_pa.tolist(), self.lmin_m.tolist()))

    @property
    def shape(self):
        return (self.strength_pa.size, self.lmin_m.size)


def parse_vary(texts):
    """A :class:`Grid` from ``NAME=LO:HI:N`` texts, one for ``strength`` (Pa)
    and one for ``lmin`` (m): N values from LO to HI, evenly spaced."""
    axes = {}
    for text in texts:
        match = re.fullmatch(r"\s*(\w+)\s*=\s*([^:]+):([^:]+):([^:]+)\s*", text)
        if not match:
            raise ValueError(f"--vary {text!r}: expected NAME=LO:HI:N, e.g. strength=3e5:5e5:4")
        name, lo, hi, n = match.groups()
        if name not in PARAMETERS:
            raise ValueError(f"--vary {text!r}: {name!r} is not identified here; vary "
                             f"{' and '.join(PARAMETERS)}")
        if name in axes:
            raise ValueError(f"--vary {name} given twice")
        try:
            lo, hi, n = float(lo), float(hi), int(n)
        except ValueError:
            raise ValueError(f"--vary {text!r}: LO and HI must be numbers and N a whole "
                             "number") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
            raise ValueError(f"--vary {text!r}: need 0 < LO < HI")
        if n < 2:
            raise ValueError(f"--vary {text!r}: N must be at least 2 to interpolate between "
                             "grid points")
        axes[name] = np.linspace(lo, hi, n)
    missing = [name for name in PARAMETERS if name not in axes]
    if missing:
        raise ValueError(f"--vary {' and '.join(missing)}=LO:HI:N missing: both "
                         f"{' and '.join(PARAMETERS)} are identified")
    return Grid(axes["strength"], axes["lmin"])


@dataclass(frozen=True)
class Run:
    """One simulation: a setup's ``name``, the grid point, the seed, its row
    ``description`` and ``folder`` (relative to the identification's folder)."""

    setup_name: str
    strength_pa: float
    lmin_m: float
    seed: int
    description: str
    folder: str


def plan_runs(setups, grid, seeds):
    """Every run for ``setups`` ({name: :class:`Setup`}) × grid × seeds 1 … ``seeds``."""
    runs = []
    for name, setup in setups.items():
        for (strength, lmin), seed in itertools.product(grid.points, range(1, seeds + 1)):
            description = f"{name}-{setup.key()}_ft{strength:.6g}_lmin{lmin:.6g}_seed{seed}"
            runs.append(Run(name, strength, lmin, seed, description, f"runs/{description}"))
    return runs


def write_table(path, runs, setups):
    """The runs as a ``yade-batch`` table (columns named like FloeSpec fields)."""
    fixed = list(next(iter(setups.values())).floe_options())
    columns = ("description", *fixed, "strength", "lmin", "seed", "acoustics", "out")
    lines = ["# identification runs: each observed test's geometry and loading at every",
             "# grid point (strength, lmin) and seed; records are made after each run",
             " ".join(columns)]
    for run in runs:
        options = setups[run.setup_name].floe_options()
        lines.append(" ".join([run.description, *(repr(options[name]) for name in fixed),
                               repr(run.strength_pa), repr(run.lmin_m), str(run.seed), "False",
                               f"'{run.folder}'"]))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class RecordAndFeatures:
    """What a worker does with a finished run (:attr:`icefrac_study.task.RowJob.after`):
    its record at ``setup``'s hydrophones and that record's features, in
    ``features.json``."""

    setup: Setup

    def __call__(self, folder):
        folder = pathlib.Path(folder)
        write_features(folder, *record_features(folder, self.setup))


def listening(setup):
    """The :class:`Listening` of a setup: its medium, hydrophones, sampling
    rate and duration, the field made for the farthest point of its floe."""
    return Listening(setup.medium(), setup.hydrophones_xyz_m, setup.fs_hz, setup.duration_s,
                     farthest_range_m(setup.size_m, setup.hydrophones_xyz_m))


def run_record(folder, setup):
    """The record at ``setup`` of the floe run in ``folder``, radiated from
    :data:`SOURCE`; returns (record, the run's ``run.json``, the number of
    its jumps inside the record, the number after its end, left out)."""
    run = read_run_json(pathlib.Path(folder) / "run.json", complete=True,
                        needs=("model", "results", "stages_s", "crack_path"))
    events = read_breaks(pathlib.Path(folder) / "breaks.csv")
    # the floe's loop can end a step past the duration; the record cannot hold that
    inside = events["t_s"] < setup.samples / setup.fs_hz
    record = recorder(listening(setup)).record(
        {name: column[inside] for name, column in events.items()}, SOURCE)
    return record, run, int(inside.sum()), int((~inside).sum())


def record_features(folder, setup):
    """The record of the run in ``folder`` at ``setup`` and its channels'
    features; returns (features, what else ``features.json`` says)."""
    clock = time.perf_counter()
    record, run, jumps, late = run_record(folder, setup)
    synthesis_s = time.perf_counter() - clock
    clock = time.perf_counter()
    features = channel_features(record, setup)
    timings = dict(record.meta["timings_s"], features=time.perf_counter() - clock)
    timings["synthesis"] = synthesis_s - timings["transfer_function"]
    model = {key: run["model"][key] for key in MODEL_KEYS}
    return features, {"setup": setup.as_dict(), "model": model,
                      "breaks": run["results"]["breaks"],
                      "peak_load_n": run["results"]["peak_load_n"],
                      "yade_stages_s": run["stages_s"],
                      "crack_speed_m_s": SOURCE.crack_speed_m_s,
                      "floe_crack_speed_m_s": run["crack_path"]["whole_record"]["speed_m_s"],
                      "jumps": jumps, "jumps_after_record": late,
                      "transfer_function_reused": record.meta["transfer_function_reused"],
                      "timings_s": timings}


def write_features(folder, features, extra):
    """Write ``features.json`` in ``folder`` (atomically)."""
    path = pathlib.Path(folder) / FEATURES_FILE
    record = {"version": FEATURES_VERSION, **extra,
              "channels": {name: np.asarray(v).tolist() for name, v in features.items()}}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    os.replace(tmp, path)


def read_features(folder, setup):
    """``features.json`` of a complete run made for ``setup``, or None when it
    is missing, of another version or made for another setup."""
    path = pathlib.Path(folder) / FEATURES_FILE
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if record.get("version") != FEATURES_VERSION or record.get("setup") != setup.as_dict():
        return None
    return record


def simulate(runs, setups, out, *, scheduler=None, workers=None, retries=1, resume=False,
             overwrite=False, stream=None):
    """Run ``runs`` (:func:`plan_runs`) on the study runner, their records and
    features made on the workers; return ({description: features.json's record
    or None}, the :class:`icefrac_study.runner.Study`). A complete run whose
    features are missing or stale gets them here."""
    from .runner import run_study
    out = pathlib.Path(out)
    table = write_table(out / "identify.table", runs, setups)
    by_description = {run.description: run for run in runs}

    def after(row):
        return RecordAndFeatures(setups[by_description[row.description].setup_name])

    study = run_study(table, out, scheduler=scheduler, workers=workers, retries=retries,
                      resume=resume, overwrite=overwrite, report=False, stream=stream,
                      after=after)
    results = {}
    for row_run in study.rows:
        run = by_description[row_run.row.description]
        setup = setups[run.setup_name]
        record = None
        if row_run.status == "complete":
            record = read_features(row_run.folder, setup)
            if record is None and completion(row_run.folder)[0] is not None:
                write_features(row_run.folder, *record_features(row_run.folder, setup))
                record = read_features(row_run.folder, setup)
        results[run.description] = record
    return results, study
