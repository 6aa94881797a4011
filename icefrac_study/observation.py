"""Observations: what a field team knows about a test, and what its hydrophones heard.

An observation is a folder holding

- ``observation.json``: ``size_m`` (floe side L), ``notch_m`` (a0),
  ``thickness_m`` (ice), ``hydrophone_xyz_m`` (a list of ``[x, y, z]``, floe
  coordinates, z the depth below the top of the ice), ``cod_rate_m_s`` (the
  COD ramp at a0/5 from the mouth), ``duration_s`` (the record from the start
  of loading) — nothing about particles; optionally ``noise_level_db`` and
  ``ice``, the model of the ice the simulations hear the floe through
  ("fluid", the paper's, or "elastic"; default icefrac_acoustics'
  ``DEFAULT_ICE``);
- ``pressure.npz``: ``t_s``, ``p_pa``, ``fs_hz``; ``p_pa`` is one channel, or
  (channels, samples) with ``hydrophones_xyz_m`` (channels, 3), in the order of
  ``observation.json``'s hydrophones. t = 0 is the start of the loading.

A floe run's own folder (``run.json`` and ``pressure.npz``) is an observation
too: its geometry, loading and duration are in ``run.json``.

:func:`read_observation` refuses, naming the problem: missing keys, values that
are not positive numbers, a noise level that is not a finite number, a
hydrophone outside the water, a record that does
not cover ``0 ≤ t < duration_s``, channels that do not match the hydrophones;
and, through :func:`icefrac_acoustics.output.read_record`, a record that is
not one (a sampling rate that does not match ``t_s``, values that are not finite).
"""
from dataclasses import dataclass, field
import hashlib
import json
import math
import numbers
import pathlib

import numpy as np

from icefrac_acoustics import Medium, Record
from icefrac_acoustics.floerun import read_run_json
from icefrac_acoustics.hydrophones import check_in_water, hydrophone_array
from icefrac_acoustics.medium import DEFAULT_ICE, ICE_MODELS, medium_for_run
from icefrac_acoustics.output import read_record

from .noiselevel import noise_level_db

OBSERVATION_FILE = "observation.json"
RECORD_FILE = "pressure.npz"
KEYS = ("size_m", "notch_m", "thickness_m", "hydrophone_xyz_m", "cod_rate_m_s", "duration_s")


@dataclass(frozen=True)
class Setup:
    """What a simulation of a test needs to know of it (SI units).

    ``hydrophones_xyz_m`` is a tuple of (x, y, z) tuples, one per channel;
    ``fs_hz`` the record's sampling rate; ``ice_density_kg_m3`` the ice the
    sound crossed (None: the default stack's); ``ice`` its model, "fluid"
    (the paper's) or "elastic" (icefrac_acoustics' default).
    """

    size_m: float
    notch_m: float
    thickness_m: float
    hydrophones_xyz_m: tuple
    cod_rate_m_s: float
    duration_s: float
    fs_hz: float
    ice_density_kg_m3: float = None
    ice: str = DEFAULT_ICE

    def __post_init__(self):
        if self.ice not in ICE_MODELS:
            raise ValueError(f"ice must be one of {', '.join(ICE_MODELS)}, got {self.ice!r}")

    @property
    def samples(self):
        """Samples of a record of ``duration_s`` at ``fs_hz``."""
        return int(round(self.duration_s * self.fs_hz))

    def medium(self):
        """The stack the sound crosses: the default one with this test's ice."""
        run = {"ice_thickness_m": self.thickness_m}
        if self.ice_density_kg_m3 is not None:
            run["ice_density_kg_m3"] = self.ice_density_kg_m3
        return medium_for_run(run, ice=self.ice)

    def floe_key(self):
        """A short name of what a floe run of this test depends on (its
        geometry, loading and duration; not the hydrophones, the sampling or
        the noise, which only its record does): runs made for one test serve
        another only if their keys are equal."""
        return hashlib.sha1(json.dumps(list(self.floe_options().values())).encode()
                            ).hexdigest()[:8]

    def floe_options(self):
        """The FloeSpec fields the test fixes, its geometry and loading."""
        return {"size": self.size_m, "notch": self.notch_m, "thickness": self.thickness_m,
                "cod_rate": self.cod_rate_m_s, "duration": self.duration_s}

    def as_dict(self):
        return {"size_m": self.size_m, "notch_m": self.notch_m,
                "thickness_m": self.thickness_m,
                "hydrophone_xyz_m": [list(h) for h in self.hydrophones_xyz_m],
                "cod_rate_m_s": self.cod_rate_m_s, "duration_s": self.duration_s,
                "fs_hz": self.fs_hz, "ice_density_kg_m3": self.ice_density_kg_m3,
                "ice": self.ice}


@dataclass
class Observation:
    """An observed test: its ``name``, ``setup``, the record as (channels,
    samples) over ``0 ≤ t < duration_s`` (``p_pa``, Pa), and its ``folder``.
    ``source`` says which kind of folder it came from; ``parameters`` holds a
    floe run's own inputs when it came from one (the truth of a synthetic
    observation); ``noise_db`` the ambient noise's spectrum level (dB re
    1 µPa²/Hz, None: a noise-free record) and ``noise_source`` where it came
    from."""

    name: str
    setup: Setup
    p_pa: np.ndarray
    folder: pathlib.Path = None
    source: str = "observation.json"
    parameters: dict = field(default_factory=dict)
    noise_db: float = None
    noise_source: str = "measured from the record"

    @property
    def record(self):
        """The record as icefrac_acoustics' :class:`Record` (always (channels, samples))."""
        fs = self.setup.fs_hz
        return Record(t_s=np.arange(self.p_pa.shape[1]) / fs, p_pa=self.p_pa, fs_hz=fs,
                      hydrophones_xyz_m=np.array(self.setup.hydrophones_xyz_m))


def read_observation(folder):
    """Read the observation in ``folder`` (see the module docstring); raise
    ``ValueError`` naming the file and what is wrong with it."""
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: no such folder")
    if (folder / OBSERVATION_FILE).is_file():
        facts, density, parameters = _observation_json(folder), None, {}
        ice = _ice(facts.get("ice", DEFAULT_ICE), folder / OBSERVATION_FILE)
        noise = _noise_level(facts, folder / OBSERVATION_FILE)
        where = source = OBSERVATION_FILE
    elif (folder / "run.json").is_file():
        facts, density, parameters = _run_json(folder)
        ice = _ice(parameters.get("ice", DEFAULT_ICE), folder / "run.json")
        where, source = "run.json", "floe run"
        noise = None
    else:
        raise ValueError(f"{folder}: neither {OBSERVATION_FILE} nor a floe run's run.json")
    medium = Medium.default(ice_thickness_m=facts["thickness_m"])
    hydrophones = _hydrophones(facts["hydrophone_xyz_m"], folder / where, medium)
    record = read_record(folder / RECORD_FILE)
    p = _channels(record, hydrophones, folder / RECORD_FILE, where)
    fs = record.fs_hz
    p = _window(record, p, fs, facts["duration_s"], folder / RECORD_FILE, where)
    setup = Setup(size_m=facts["size_m"], notch_m=facts["notch_m"],
                  thickness_m=facts["thickness_m"],
                  hydrophones_xyz_m=tuple(tuple(map(float, h)) for h in hydrophones),
                  cod_rate_m_s=facts["cod_rate_m_s"], duration_s=facts["duration_s"],
                  fs_hz=fs, ice_density_kg_m3=density, ice=ice)
    if noise is None:
        try:
            noise = (noise_level_db(p, fs), "measured from the record")
        except ValueError as error:
            raise ValueError(f"{folder / RECORD_FILE}: {error}; give noise_level_db in "
                             f"{OBSERVATION_FILE}") from None
    return Observation(folder.resolve().name, setup, p, folder, source, parameters, *noise)


def write_observation(folder, setup, p_pa, **extra):
    """Write an observation folder (``observation.json`` and ``pressure.npz``)
    from a ``setup`` and its record ``p_pa`` (channels, samples), Pa, sampled
    at ``setup.fs_hz`` from t = 0: what a field team would hand over;
    ``extra`` keys (``noise_level_db``) go into ``observation.json``."""
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    p = np.atleast_2d(np.asarray(p_pa, dtype=float))
    facts = {**{k: v for k, v in setup.as_dict().items() if k in KEYS + ("ice",)}, **extra}
    (folder / OBSERVATION_FILE).write_text(json.dumps(facts, indent=2) + "\n")
    np.savez_compressed(folder / RECORD_FILE, t_s=np.arange(p.shape[1]) / setup.fs_hz,
                        p_pa=p[0] if p.shape[0] == 1 else p, fs_hz=np.float64(setup.fs_hz),
                        hydrophones_xyz_m=np.array(setup.hydrophones_xyz_m, dtype=float))
    return folder


def _observation_json(folder):
    path = folder / OBSERVATION_FILE
    try:
        facts = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: unreadable ({error})") from None
    if not isinstance(facts, dict):
        raise ValueError(f"{path}: expected an object with the keys {', '.join(KEYS)}")
    missing = [k for k in KEYS if k not in facts]
    if missing:
        raise ValueError(f"{path}: missing key(s) {', '.join(missing)} (an observation "
                         f"needs {', '.join(KEYS)})")
    _check_numbers(facts, path)
    return facts


def _ice(value, path):
    if value not in ICE_MODELS:
        raise ValueError(f"{path}: ice must be one of {', '.join(ICE_MODELS)}, got {value!r}")
    return value


def _noise_level(facts, path):
    """(level, its source) when ``observation.json`` gives the noise level, else None."""
    if "noise_level_db" not in facts:
        return None
    value = facts["noise_level_db"]
    if value is None:
        return None, f"{OBSERVATION_FILE} (noise-free)"
    if (isinstance(value, bool) or not isinstance(value, numbers.Real)
            or not math.isfinite(value)):
        raise ValueError(f"{path}: noise_level_db must be a finite number (dB re 1 µPa²/Hz) "
                         f"or null, got {value!r}")
    return float(value), OBSERVATION_FILE


def _run_json(folder):
    path = folder / "run.json"
    run = read_run_json(path, complete=True)
    parameters = run.get("parameters") or {}
    facts = {"size_m": run.get("floe_size_m"), "notch_m": run.get("notch_m"),
             "thickness_m": run.get("ice_thickness_m"),
             "hydrophone_xyz_m": run.get("hydrophone_xyz_m"),
             "cod_rate_m_s": parameters.get("cod_rate"),
             "duration_s": parameters.get("duration")}
    missing = [k for k, v in facts.items() if v is None]
    if missing:
        raise ValueError(f"{path}: a floe run's run.json without {', '.join(missing)}")
    _check_numbers(facts, path)
    # a record made for an array names its hydrophones; the run's own is one
    try:
        with np.load(folder / RECORD_FILE) as data:
            if "hydrophones_xyz_m" in data:
                facts["hydrophone_xyz_m"] = np.array(data["hydrophones_xyz_m"]).tolist()
    except (OSError, ValueError):
        pass  # read_record says what is wrong with it
    return facts, run.get("ice_density_kg_m3"), parameters


def _check_numbers(facts, path):
    for key in ("size_m", "notch_m", "thickness_m", "cod_rate_m_s", "duration_s"):
        value = facts[key]
        if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                or not math.isfinite(value) or value <= 0):
            raise ValueError(f"{path}: {key} must be a positive number, got {value!r}")
    if facts["notch_m"] >= facts["size_m"]:
        raise ValueError(f"{path}: notch_m = {facts['notch_m']} m must be shorter than "
                         f"size_m = {facts['size_m']} m")


def _hydrophones(xyz, path, medium):
    try:
        hydrophones, one = hydrophone_array(xyz)
        check_in_water(hydrophones, medium, one)
    except ValueError as error:
        raise ValueError(f"{path}: hydrophone_xyz_m: {error}") from None
    return hydrophones


def _channels(record, hydrophones, path, where):
    p = np.atleast_2d(np.asarray(record.p_pa, dtype=float))  # its shape read_record checked
    if p.shape[0] != hydrophones.shape[0]:
        raise ValueError(f"{path}: p_pa has {p.shape[0]} channel(s) but {where} gives "
                         f"{hydrophones.shape[0]} hydrophone(s)")
    if record.p_pa.ndim == 2 and record.hydrophones_xyz_m is None:
        raise ValueError(f"{path}: p_pa has {p.shape[0]} channels but no "
                         "hydrophones_xyz_m says where they were")
    if record.hydrophones_xyz_m is not None:
        listed = np.atleast_2d(record.hydrophones_xyz_m)
        if listed.shape != hydrophones.shape or not np.allclose(listed, hydrophones,
                                                                 atol=1e-6):
            raise ValueError(f"{path}: hydrophones_xyz_m {listed.tolist()} differ from "
                             f"{where}'s hydrophone_xyz_m {hydrophones.tolist()}")
    return p


def _window(record, p, fs, duration, path, where):
    """The record over 0 ≤ t < duration."""
    t0 = float(record.t_s[0])
    first = int(round(-t0 * fs))
    if first < 0:
        raise ValueError(f"{path}: the record starts at t = {t0:g} s, after the loading "
                         "started (t = 0): it must cover the whole duration")
    wanted = int(round(duration * fs))
    have = p.shape[1] - first
    if have < wanted:
        raise ValueError(f"{path}: the record lasts {have / fs:g} s from t = 0, shorter "
                         f"than duration_s = {duration:g} s in {where}")
    return np.ascontiguousarray(p[:, first:first + wanted])
