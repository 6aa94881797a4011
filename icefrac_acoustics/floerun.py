"""A floe run's folder, read: ``run.json``, ``history.csv``, and when a run is complete.

The formats are those of docs/formats.md ("A floe run's folder"). The floe
(``yade_scripts/icefloe/record.py``) writes these files under these names
and columns; the acoustics' command line, the studies and the reports read
them here, and nowhere else.

A run is complete when its ``run.json`` says ``"status": "complete"`` (the
floe writes it last, by an atomic rename) and the files it implies are there:
``breaks.csv``, ``history.csv``, and ``pressure.npz`` when its acoustics are
``"done"``. A killed run's folder says ``"running"``, a run stopped by an
error ``"failed"`` (with the ``failure``'s stage and reason), or has no
``run.json`` yet; it is never taken as a result.
"""
from dataclasses import dataclass
import json
import math
import numbers
import pathlib

import numpy as np

from .events import read_breaks

RUN_FILE = "run.json"
BREAKS_FILE = "breaks.csv"
HISTORY_FILE = "history.csv"
RECORD_FILE = "pressure.npz"
#: ``history.csv``'s columns, one row per servo update (units in the names).
HISTORY_COLUMNS = ("t_s", "jack_force_n", "cod_m", "cmod_m", "broken_links", "cod_target_m",
                   "stroke_m")
#: Statuses a ``run.json`` can have.
STATUSES = ("running", "complete", "failed")
#: Keys that must be positive numbers wherever a ``run.json`` has them.
POSITIVE_KEYS = ("floe_size_m", "notch_m", "ice_thickness_m", "ice_density_kg_m3")
#: Keys that must be JSON objects wherever a ``run.json`` has them.
OBJECT_KEYS = ("parameters", "model", "results", "energy", "crack_path", "stages_s",
               "damping", "acoustics", "versions", "failure")


def read_run_json(path, complete=False, needs=()):
    """``run.json`` at ``path`` as a dict, its keys' types checked.

    With ``complete``, the run must say ``"status": "complete"``; ``needs``
    names the keys the caller reads. Raises ValueError naming the file and
    the key.
    """
    path = pathlib.Path(path)
    try:
        info = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: cannot read it ({error})") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not valid JSON ({error})") from None
    if not isinstance(info, dict):
        raise ValueError(f"{path}: expected a JSON object, got {type(info).__name__}")
    status = info.get("status")
    if status is not None and status not in STATUSES:
        raise ValueError(f"{path}: status {status!r} is none of {', '.join(STATUSES)}")
    if complete:
        if status != "complete":
            raise ValueError(f"{path}: status {status!r}, not 'complete' (killed or failed "
                             "run?)" + _failure(info))
    missing = [key for key in needs if key not in info]
    if missing:
        raise ValueError(f"{path}: no {', '.join(missing)}")
    for key in POSITIVE_KEYS:
        if key in info and not _positive(info[key]):
            raise ValueError(f"{path}: {key} must be a positive number, got {info[key]!r}")
    for key in OBJECT_KEYS:
        if key in info and not isinstance(info[key], dict):
            raise ValueError(f"{path}: {key} must be an object, got {info[key]!r}")
    if "seed" in info and (isinstance(info["seed"], bool)
                           or not isinstance(info["seed"], numbers.Integral)):
        raise ValueError(f"{path}: seed must be an integer, got {info['seed']!r}")
    xyz = info.get("hydrophone_xyz_m")
    if xyz is not None and not (isinstance(xyz, list) and len(xyz) == 3
                                and all(_finite(v) for v in xyz)):
        raise ValueError(f"{path}: hydrophone_xyz_m must be three numbers [x, y, z], "
                         f"got {xyz!r}")
    return info


def run_json_beside(path):
    """The ``run.json`` in the folder of ``path`` (a file of a run), or {} when it has none."""
    beside = pathlib.Path(path).with_name(RUN_FILE)
    return read_run_json(beside) if beside.is_file() else {}


def completion(folder):
    """``(run.json's record, "")`` for a complete run, else ``(None, reason)``."""
    folder = pathlib.Path(folder)
    path = folder / RUN_FILE
    if not path.is_file():
        return None, (f"{folder}: no {RUN_FILE}" if folder.is_dir() else f"{folder}: no folder")
    try:
        info = read_run_json(path)
    except ValueError as error:
        return None, f"unreadable: {error}"
    if info.get("status") != "complete":
        return None, (f"{path}: status {info.get('status')!r}, not 'complete' (killed run?)"
                      + _failure(info))
    missing = [name for name in files_of(info) if not (folder / name).is_file()]
    if missing:
        return None, f"{folder}: complete in {RUN_FILE} but {', '.join(missing)} missing"
    return info, ""


def files_of(info):
    """The files a run whose ``run.json`` is ``info`` holds besides it."""
    done = (info.get("acoustics") or {}).get("status") == "done"
    return (BREAKS_FILE, HISTORY_FILE) + ((RECORD_FILE,) if done else ())


def read_history(path, needs=HISTORY_COLUMNS):
    """``history.csv`` as a dict of float arrays, one per column of its header.

    ``needs`` names the columns the caller reads. Raises ValueError naming
    the file when one is missing or there are no rows, and the line of a row
    that is not numbers.
    """
    path = pathlib.Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{path}: cannot read it ({error})") from None
    if not lines:
        raise ValueError(f"{path}: empty file, expected the header {','.join(HISTORY_COLUMNS)}")
    header = [name.strip() for name in lines[0].split(",")]
    missing = [c for c in needs if c not in header]
    if missing:
        raise ValueError(f"{path}: not a load history, no column(s) {', '.join(missing)}")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            raise ValueError(f"{path}:{number}: {len(fields)} fields, header has {len(header)}")
        try:
            rows.append([float(v) for v in fields])
        except ValueError as error:
            raise ValueError(f"{path}:{number}: {error}") from None
    if not rows:
        raise ValueError(f"{path}: no rows after the header")
    data = np.array(rows, dtype=float)
    return {name: data[:, k] for k, name in enumerate(header)}


@dataclass
class FloeRun:
    """A complete run read from its ``folder``: ``info`` (``run.json``),
    ``breaks`` (:func:`.events.read_breaks`), ``history``
    (:func:`read_history`) and ``record`` (:func:`.output.read_record`; None
    when not asked for)."""

    folder: pathlib.Path
    info: dict
    breaks: dict
    history: dict
    record: object = None


def read_run(folder, record=True, needs=()):
    """The complete run in ``folder``, with its record unless ``record`` is
    false, its ``run.json`` holding the keys ``needs``; ValueError naming the
    file and what is wrong with it."""
    folder = pathlib.Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: no such run folder")
    info = read_run_json(folder / RUN_FILE, complete=True, needs=needs)
    wanted = files_of(info) + ((RECORD_FILE,) if record else ())
    missing = [name for name in dict.fromkeys(wanted) if not (folder / name).is_file()]
    if missing:
        raise ValueError(f"{folder}: missing {', '.join(missing)}")
    if record:
        # here, not at the top: the record reader needs the synthesis, and a floe
        # run that imports this module for its file names needs none of it
        from .output import read_record
    return FloeRun(folder, info, read_breaks(folder / BREAKS_FILE),
                   read_history(folder / HISTORY_FILE),
                   read_record(folder / RECORD_FILE) if record else None)


def json_default(value):
    """numpy scalars and arrays in JSON (``json.dump``'s ``default``), as
    ``run.json`` and ``locate.json`` are written."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON: {type(value).__name__}")


def _failure(info):
    failure = info.get("failure")
    if not isinstance(failure, dict):
        return ""
    return f"; failed in {failure.get('stage')}: {failure.get('reason')}"


def _finite(value):
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))


def _positive(value):
    return _finite(value) and value > 0
