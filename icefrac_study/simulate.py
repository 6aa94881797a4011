"""The simulations of an identification: every parameter point × seed × observed floe as
one floe run on the study runner, its records and features made on the worker.

A parameter point is a link strength ft (``strength``, Pa) and a minimum
particle distance (``lmin``, m); everything else is FloeSpec's default, so
``lmax = 2 lmin`` and the particle count follows the spacing. Each run takes
an observed test's geometry and loading (side, notch, thickness, COD rate,
duration) and is written without its own acoustics, figures or energy
balance, which the features do not need. A run is keyed by what it depends
on — those facts, the point and the seed — so that tests with the same floe
share their runs, and a resumed or refined identification finds every run
made before and never repeats one.

On the worker, :class:`RecordAndFeatures` then makes the run's records as
each observation hears them (:class:`Hearing`: its hydrophones, sampling
rate, ambient noise): one record per crack speed of :data:`SPEEDS_M_S`,
with the noise of the observation's level drawn from a seed of the run's
own, and writes their features into ``features_<key>.json``. The crack
speed is not the floe's: a hydrophone record does not say how fast its
crack ran, nor does a floe of a few dozen particle spacings measure it
(its estimate scatters threefold between seeds), so every identification
finds the speed of each record beside the ice's parameters (:mod:`.misfit`).
"""
from dataclasses import dataclass
import hashlib
import itertools
import json
import os
import pathlib
import re
import tempfile
import time

import numpy as np

from icefrac_acoustics import AmbientNoise, CrackSource, add_noise, read_breaks
from icefrac_acoustics.floerun import completion, read_run_json

from .features import NAMES, channel_features
from .observation import Setup
from .recording import Listening, farthest_range_m, recorder

#: What :class:`RecordAndFeatures` writes; features of another version are made again.
FEATURES_VERSION = 4
#: The crack speeds every simulated record is made at, m/s: from a crack seven
#: times slower than the field records' 430 m/s (Xie 1994; the model's 8 m
#: floes measure 130 m/s and less) to one near the ice's Rayleigh-wave speed.
SPEEDS_M_S = tuple(float(f"{v:.4g}") for v in np.geomspace(60.0, 1600.0, 10))
#: What an identification's floe run goes without: its own record (made on the
#: worker as each observation hears it), figures and the energy balance.
RUN_SWITCHES = {"acoustics": False, "figures": False, "energy": False}
#: The parameters identified, their keys and units.
PARAMETERS = ("strength", "lmin")
KEYS = {"strength": "strength_pa", "lmin": "lmin_m"}
UNITS = {"strength": "Pa", "lmin": "m"}
#: What the runs' ``run.json`` ``model`` says of the particle system, kept with the features.
MODEL_KEYS = ("micro_fracture_energy_j_m2", "mean_spacing_m", "mean_link_length_m",
              "link_ductility", "particles", "links")


def key_value(value):
    """A parameter value as runs are keyed by it: six significant digits, so
    that a value reached by two routes (a grid, a refined grid) is one run."""
    return float(f"{float(value):.6g}")


@dataclass(frozen=True)
class Grid:
    """The parameters tried: ``strength_pa`` and ``lmin_m``, increasing arrays
    (one value: the parameter is fixed, not identified)."""

    strength_pa: np.ndarray
    lmin_m: np.ndarray

    @property
    def axes(self):
        """{parameter: values}, in :data:`PARAMETERS` order."""
        return {"strength": self.strength_pa, "lmin": self.lmin_m}

    @property
    def points(self):
        """Every (strength, lmin) pair, strength varying slowest."""
        return list(itertools.product(self.strength_pa.tolist(), self.lmin_m.tolist()))

    @property
    def shape(self):
        return (self.strength_pa.size, self.lmin_m.size)

    @property
    def varied(self):
        """The parameters with more than one value: the ones identified."""
        return [name for name, values in self.axes.items() if values.size > 1]

    def step(self, name):
        """The spacing of a parameter's values (0 for a fixed one)."""
        values = self.axes[name]
        return float(values[1] - values[0]) if values.size > 1 else 0.0

    def as_dict(self):
        return {KEYS[name]: values.tolist() for name, values in self.axes.items()}


def make_grid(strength_pa, lmin_m):
    """A :class:`Grid` of these values, each as runs are keyed (:func:`key_value`)."""
    return Grid(np.array([key_value(v) for v in np.atleast_1d(strength_pa)]),
                np.array([key_value(v) for v in np.atleast_1d(lmin_m)]))


def parse_vary(texts):
    """A :class:`Grid` from ``NAME=LO:HI:N`` texts (N values from LO to HI,
    evenly spaced, N ≥ 2) or ``NAME=VALUE`` (the parameter fixed), one for
    ``strength`` (Pa) and one for ``lmin`` (m)."""
    axes = {}
    for text in texts:
        match = re.fullmatch(r"\s*(\w+)\s*=\s*([^:]+?)\s*(?::([^:]+):([^:]+))?\s*", text)
        if not match:
            raise ValueError(f"--vary {text!r}: expected NAME=LO:HI:N, e.g. strength=3e5:5e5:4, "
                             "or NAME=VALUE")
        name, lo, hi, n = match.groups()
        if name not in PARAMETERS:
            raise ValueError(f"--vary {text!r}: {name!r} is not identified here; vary "
                             f"{' and '.join(PARAMETERS)}")
        if name in axes:
            raise ValueError(f"--vary {name} given twice")
        try:
            lo = float(lo)
            hi, n = (lo, 1) if hi is None else (float(hi), int(n))
        except ValueError:
            raise ValueError(f"--vary {text!r}: LO and HI must be numbers and N a whole "
                             "number") from None
        if n == 1 and hi == lo:
            if not (np.isfinite(lo) and lo > 0):
                raise ValueError(f"--vary {text!r}: the value must be a positive number")
            axes[name] = np.array([lo])
            continue
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
            raise ValueError(f"--vary {text!r}: need 0 < LO < HI")
        if n < 2:
            raise ValueError(f"--vary {text!r}: N must be at least 2 to interpolate between "
                             f"grid points (or give {name}=VALUE to fix it)")
        axes[name] = np.linspace(lo, hi, n)
    missing = [name for name in PARAMETERS if name not in axes]
    if missing:
        raise ValueError(f"--vary {' and '.join(missing)}=LO:HI:N missing: both "
                         f"{' and '.join(PARAMETERS)} are needed (NAME=VALUE fixes one)")
    if not any(values.size > 1 for values in axes.values()):
        raise ValueError("--vary: every parameter has a single value; nothing to identify")
    return make_grid(axes["strength"], axes["lmin"])


def floe_spec(setup, strength_pa, lmin_m, seed=1):
    """The FloeSpec of a run of ``setup`` at a parameter point (unchecked; its
    folder one that exists)."""
    from icefloe.spec import FloeSpec
    return FloeSpec(**setup.floe_options(), strength=strength_pa, lmin=lmin_m, seed=seed,
                    **RUN_SWITCHES, out=tempfile.gettempdir())


def allowed_range(name):
    """(lowest, highest) value of a parameter that the floe model runs, both
    excluded, and why: the strength any positive number; lmin below the
    spacing at which the crack band's εb/εp = ductility · ductility_spacing /
    L̄ (L̄ = 1.5 lmin) falls to 1 (docs/floe.md)."""
    from icefloe.spec import FloeSpec
    spec = FloeSpec()
    if name == "lmin" and spec.softening == "crack-band":
        highest = spec.ductility * spec.ductility_spacing / 1.5
        return 0.0, highest, (f"lmin < {highest:.4g} m: the crack band's εb/εp = "
                              f"{spec.ductility:g} · {spec.ductility_spacing:g} m / (1.5 lmin) "
                              "must exceed 1")
    return 0.0, np.inf, f"{name} > 0"


def check_points(points, setups):
    """Refuse, before any run, a point that the floe model would refuse for any
    of ``setups`` ({name: :class:`Setup`}), naming the parameter, the point
    and the range the model allows."""
    default = floe_spec(next(iter(setups.values())), 4e5, None)
    for name, setup in setups.items():
        try:   # what is wrong at the model's own point is not the grid's doing
            floe_spec(setup, default.strength, default.lmin).check()
        except ValueError as error:
            raise ValueError(f"{name}: the floe model refuses this test: {error}") from None
    for (strength, lmin), (name, setup) in itertools.product(points, setups.items()):
        try:
            floe_spec(setup, strength, lmin).check()
        except ValueError as error:
            blamed = []
            for parameter, value in (("strength", strength), ("lmin", lmin)):
                trial = {"strength_pa": default.strength, "lmin_m": default.lmin,
                         KEYS[parameter]: value}
                try:
                    floe_spec(setup, **trial).check()
                except ValueError:
                    blamed.append(parameter)
            parameter = blamed[0] if blamed else "lmin"
            value = strength if parameter == "strength" else lmin
            raise ValueError(
                f"--vary {parameter}: the floe model refuses the grid point strength = "
                f"{strength:.6g} Pa, lmin = {lmin:.6g} m for {name} ({error}); it allows "
                f"{allowed_range(parameter)[2]}, and {parameter} = {value:.6g} "
                f"{UNITS[parameter]} is outside") from None


@dataclass(frozen=True)
class Run:
    """One floe run: its floe (``floe``: a name of the test's floe facts), the
    point, the seed; named and placed by them alone."""

    floe: str
    strength_pa: float
    lmin_m: float
    seed: int

    @property
    def description(self):
        return f"{self.floe}_ft{self.strength_pa:.6g}_lmin{self.lmin_m:.6g}_seed{self.seed}"

    @property
    def folder(self):
        """The run's folder, relative to the identification's."""
        return f"runs/{self.description}"

    @property
    def point(self):
        return (self.strength_pa, self.lmin_m)

    def noise_seed(self):
        """The seed of the ambient noise added to this run's records: its own,
        from its name, so that a study is reproducible run by run."""
        return int(hashlib.sha1(self.description.encode()).hexdigest()[:8], 16)


def floe_name(setup):
    """The name runs of ``setup``'s floe go by: its side and :meth:`Setup.floe_key`."""
    return f"{setup.size_m:g}m-{setup.floe_key()}"


def plan_runs(setups, points, seeds):
    """Every run of ``setups`` ({name: :class:`Setup`}; tests of the same floe
    share their runs) × ``points`` × seeds 1 … ``seeds``, each once."""
    floes = dict.fromkeys(floe_name(setup) for setup in setups.values())
    return [Run(floe, key_value(strength), key_value(lmin), seed)
            for floe in floes for (strength, lmin) in points for seed in range(1, seeds + 1)]


def write_table(path, runs, setups):
    """The runs as a ``yade-batch`` table (columns named like FloeSpec fields)."""
    by_floe = {floe_name(setup): setup for setup in setups.values()}
    fixed = list(next(iter(by_floe.values())).floe_options())
    columns = ("description", *fixed, "strength", "lmin", "seed", *RUN_SWITCHES, "out")
    lines = ["# identification runs: each observed floe's geometry and loading at every",
             "# parameter point (strength, lmin) and seed; records are made after each run",
             "# (no figures, no energy balance: the features need neither)",
             " ".join(columns)]
    for run in runs:
        options = by_floe[run.floe].floe_options()
        lines.append(" ".join([run.description, *(repr(options[name]) for name in fixed),
                               repr(run.strength_pa), repr(run.lmin_m), str(run.seed),
                               *map(repr, RUN_SWITCHES.values()), f"'{run.folder}'"]))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class Hearing:
    """How an observation hears a floe run: its ``setup`` (hydrophones,
    sampling rate, duration, ice), the ambient noise's spectrum level
    ``noise_db`` (dB re 1 µPa²/Hz, flat; None: none) and the crack
    ``speeds_m_s`` its records are made at."""

    setup: Setup
    noise_db: float = None
    speeds_m_s: tuple = SPEEDS_M_S

    def as_dict(self):
        return {"setup": self.setup.as_dict(), "noise_db_re_1upa2_per_hz": self.noise_db,
                "crack_speeds_m_s": list(self.speeds_m_s), "features": list(NAMES),
                "version": FEATURES_VERSION}

    def key(self):
        """A short name of the hearing: its features file is ``features_<key>.json``."""
        return hashlib.sha1(json.dumps(self.as_dict()).encode()).hexdigest()[:10]

    def listening(self):
        """The :class:`~.recording.Listening` of the setup, its field made for
        the farthest point of the floe."""
        setup = self.setup
        return Listening(setup.medium(), setup.hydrophones_xyz_m, setup.fs_hz,
                         setup.duration_s, farthest_range_m(setup.size_m,
                                                            setup.hydrophones_xyz_m))


def features_path(folder, hearing):
    return pathlib.Path(folder) / f"features_{hearing.key()}.json"


@dataclass(frozen=True)
class RecordAndFeatures:
    """What a worker does with a finished run (:attr:`icefrac_study.task.RowJob.after`):
    its records as each of ``hearings`` hears them and their features, in
    ``features_<key>.json``."""

    hearings: tuple
    noise_seed: int

    def __call__(self, folder):
        for hearing in self.hearings:
            write_features(folder, hearing, *record_features(folder, hearing, self.noise_seed))


def run_events(folder, setup):
    """The crack jumps of the run in ``folder`` inside ``setup``'s record, its
    ``run.json``, and how many jumps came after the record's end (left out)."""
    run = read_run_json(pathlib.Path(folder) / "run.json", complete=True,
                        needs=("model", "results", "stages_s", "crack_path"))
    events = read_breaks(pathlib.Path(folder) / "breaks.csv")
    # the floe's loop can end a step past the duration; the record cannot hold that
    inside = events["t_s"] < setup.samples / setup.fs_hz
    return {name: column[inside] for name, column in events.items()}, run, int((~inside).sum())


def run_record(folder, setup, source, noise=None):
    """The record at ``setup`` of the floe run in ``folder``, radiated from
    ``source`` (:class:`icefrac_acoustics.CrackSource`), with ``noise``
    (:class:`icefrac_acoustics.AmbientNoise`, or None) added."""
    events, _, _ = run_events(folder, setup)
    record = recorder(Hearing(setup).listening()).record(events, source)
    return record if noise is None else add_noise(record, noise)


def record_features(folder, hearing, noise_seed):
    """The features of the run in ``folder`` as ``hearing`` hears it, one set
    per crack speed; returns (their channel features, what else the file says)."""
    clock = time.perf_counter()
    events, run, late = run_events(folder, hearing.setup)
    rec = recorder(hearing.listening())
    noise = None if hearing.noise_db is None else AmbientNoise(hearing.noise_db, seed=noise_seed)
    per_speed, timings = [], dict.fromkeys(("transfer_function", "synthesis", "features"), 0.0)
    for speed in hearing.speeds_m_s:
        start = time.perf_counter()
        record = rec.record(events, CrackSource(crack_speed_m_s=speed))
        timings["transfer_function"] += record.meta["timings_s"]["transfer_function"]
        if noise is not None:
            record = add_noise(record, noise)
        timings["synthesis"] += time.perf_counter() - start
        start = time.perf_counter()
        per_speed.append(channel_features(record, hearing.setup))
        timings["features"] += time.perf_counter() - start
    timings["synthesis"] -= timings["transfer_function"]
    timings["total"] = time.perf_counter() - clock
    model = {key: run["model"][key] for key in MODEL_KEYS}
    return per_speed, {"model": model, "breaks": run["results"]["breaks"],
                       "peak_load_n": run["results"]["peak_load_n"],
                       "yade_stages_s": run["stages_s"],
                       "floe_crack_speed_m_s": run["crack_path"]["whole_record"]["speed_m_s"],
                       "jumps": int(events["t_s"].size), "jumps_after_record": late,
                       "noise_seed": noise_seed if noise is not None else None,
                       "transfer_function_reused": bool(rec.fields), "timings_s": timings}


def write_features(folder, hearing, per_speed, extra):
    """Write ``features_<key>.json`` in ``folder`` (atomically)."""
    path = features_path(folder, hearing)
    record = {"hearing": hearing.as_dict(), **extra,
              "channels": [{name: np.asarray(v).tolist() for name, v in features.items()}
                           for features in per_speed]}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    os.replace(tmp, path)


def read_features(folder, hearing):
    """The features file of a run as ``hearing`` hears it, or None when it is
    missing or unreadable."""
    try:
        record = json.loads(features_path(folder, hearing).read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return record if record.get("hearing") == hearing.as_dict() else None


def features_of(folder, hearings, noise_seed):
    """{hearing key: features record} of a complete run, made here where missing."""
    out = {}
    for hearing in hearings:
        record = read_features(folder, hearing)
        if record is None:
            write_features(folder, hearing, *record_features(folder, hearing, noise_seed))
            record = read_features(folder, hearing)
        out[hearing.key()] = record
    return out


def simulate(runs, setups, hearings, out, *, scheduler=None, workers=None, retries=1,
             resume=False, overwrite=False, stream=None):
    """Run ``runs`` (:func:`plan_runs`) on the study runner, their features made
    on the workers as ``hearings`` ({floe name: [:class:`Hearing`]}) hear them;
    return ({description: {hearing key: features record} or None for a run
    that failed}, the :class:`icefrac_study.runner.Study`). A complete run
    whose features are missing gets them here."""
    from .runner import run_study
    out = pathlib.Path(out)
    table = write_table(out / "identify.table", runs, setups)
    by_description = {run.description: run for run in runs}

    def after(row):
        run = by_description[row.description]
        return RecordAndFeatures(tuple(hearings[run.floe]), run.noise_seed())

    study = run_study(table, out, scheduler=scheduler, workers=workers, retries=retries,
                      resume=resume, overwrite=overwrite, report=False, stream=stream,
                      after=after)
    results = {}
    for row_run in study.rows:
        run = by_description[row_run.row.description]
        record = None
        if row_run.status == "complete" and completion(row_run.folder)[0] is not None:
            record = features_of(row_run.folder, hearings[run.floe], run.noise_seed())
        results[run.description] = record
    return results, study
