"""Hydrophone positions: one (x, y, z) or an array of them, checked; ``ARRAY.csv`` files.

Positions are in floe coordinates (docs/formats.md): x, y in the floe's plane from
its lower-left corner, z the depth below the top of the ice, all in m.
"""
import csv
import pathlib

import numpy as np

ARRAY_COLUMNS = ("x_m", "y_m", "z_m")


def hydrophone_array(xyz):
    """Hydrophone positions as an (N, 3) float array, and whether they were
    given as one (x, y, z) rather than as rows.

    Raises ValueError naming what is wrong (shape, non-finite values).
    """
    try:
        array = np.array(xyz, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"hydrophone_xyz_m must be numbers: (x, y, z) or rows of them, "
                         f"got {xyz!r}") from None
    one = array.ndim == 1
    if one and array.size != 3:
        raise ValueError(f"hydrophone_xyz_m must be three numbers (x, y, z), got {xyz!r}")
    array = np.atleast_2d(array)
    if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] == 0:
        raise ValueError("hydrophone_xyz_m must be (x, y, z) or an (N, 3) array, one "
                         f"hydrophone a row, got shape {np.shape(xyz)}")
    bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
    if bad.size:
        raise ValueError(f"hydrophone_xyz_m must be finite, got {array[bad[0]].tolist()}"
                         + ("" if one else f" in row {bad[0]}"))
    return array, one


def check_in_water(hydrophones, medium, one_channel=False):
    """Raise ValueError naming the first hydrophone (row) not in the water layer."""
    for i, z in enumerate(np.atleast_2d(hydrophones)[:, 2]):
        try:
            medium.check_receiver_depth(z)
        except ValueError as error:
            raise ValueError(str(error) if one_channel else f"hydrophone {i}: {error}") \
                from None


def read_array(path):
    """Read ``ARRAY.csv`` (header ``x_m,y_m,z_m``, one hydrophone a row) into
    an (N, 3) array; raises ValueError naming the file and the line (the
    header is line 1) of a row that is not three finite numbers, and the
    file of one that is not text."""
    path = pathlib.Path(path)
    try:
        # utf-8-sig: a spreadsheet's "CSV UTF-8" starts with a byte-order mark
        with path.open(newline="", encoding="utf-8-sig") as stream:
            rows = [row for row in csv.reader(stream) if row]
    except OSError as error:
        raise ValueError(f"{path}: cannot read the hydrophone array ({error})") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not a text file (byte {error.start} is not "
                         f"{error.encoding}): expected a CSV table of hydrophones") from None
    if not rows:
        raise ValueError(f"{path}: empty file, expected the header {','.join(ARRAY_COLUMNS)}")
    header = [name.strip() for name in rows[0]]
    missing = [c for c in ARRAY_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; expected "
                         f"{','.join(ARRAY_COLUMNS)}")
    columns = [header.index(c) for c in ARRAY_COLUMNS]
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{line}: {len(row)} fields, header has {len(header)}")
        try:
            values.append([float(row[j]) for j in columns])
        except ValueError as error:
            raise ValueError(f"{path}:{line}: {error}") from None
        if not np.all(np.isfinite(values[-1])):
            raise ValueError(f"{path}:{line}: {','.join(ARRAY_COLUMNS)} must be finite, got "
                             f"{values[-1]}")
    if not values:
        raise ValueError(f"{path}: no hydrophones (no rows after the header)")
    return hydrophone_array(values)[0]
