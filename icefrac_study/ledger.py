"""``study.csv``: one line per table row, rewritten (atomically) as rows finish.

Columns: ``description``, ``line``, the table's parameters (as written in the
table), ``status`` (``complete``, ``failed``, ``stopped``: started, then the
study stopped; ``not run``), ``attempts`` (the row's starts, one whose worker
died included; a row kept by ``--resume`` keeps its earlier count), ``host``,
``worker``, ``wall_time_s`` (the attempt that finished, YADE's start
included), ``peak_memory_mib`` (YADE's peak resident memory), ``peak_load_n``
and ``breaks`` (from the run's ``run.json``), ``folder``, ``message`` (why a
row failed, or a note).
"""
import csv
import os
import pathlib

RESULT_COLUMNS = ("status", "attempts", "host", "worker", "wall_time_s", "peak_memory_mib",
                  "peak_load_n", "breaks", "folder", "message")


def columns(parameters):
    return ("description", "line", *parameters, *RESULT_COLUMNS)


def write_ledger(path, parameters, records):
    """Write ``records`` (dicts keyed by :func:`columns`) to ``path``."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns(parameters), extrasaction="ignore")
        writer.writeheader()
        for record in records:
            writer.writerow({k: ("" if v is None else v) for k, v in record.items()})
    os.replace(tmp, path)


def read_ledger(path):
    """The records of an earlier ``study.csv`` by (description, line) as text;
    {} when there is none."""
    path = pathlib.Path(path)
    if not path.is_file():
        return {}
    with open(path, newline="") as f:
        return {(record.get("description"), record.get("line")): record
                for record in csv.DictReader(f)}
