"""The crack-jump table: ``breaks.csv`` as written by the YADE side.

Columns (docs/formats.md): ``t_s, iter, id1, id2, x_m, y_m, length_m, nx, ny,
opening_m, energy_j``, one row per broken link in time order; optional extra
columns ``tx, ty`` give the jump's direction in the floe plane.
"""
import csv
import pathlib

import numpy as np

from .source import crack_normals

COLUMNS = ("t_s", "iter", "id1", "id2", "x_m", "y_m", "length_m", "nx", "ny",
           "opening_m", "energy_j")
DIRECTION_COLUMNS = ("tx", "ty")


def read_breaks(path):
    """Read ``breaks.csv`` into a dict of float arrays, validated.

    Raises ValueError naming the file, line and column of anything unreadable,
    and the file of one that is not text.
    """
    path = pathlib.Path(path)
    # utf-8-sig: a spreadsheet's "CSV UTF-8" starts with a byte-order mark
    with path.open(newline="", encoding="utf-8-sig") as stream:
        reader = csv.reader(stream)
        try:
            header = [name.strip() for name in next(reader)]
            rows = []
            for row in reader:
                if not row:
                    continue
                line = reader.line_num
                if len(row) != len(header):
                    raise ValueError(f"{path}:{line}: {len(row)} fields, header has "
                                     f"{len(header)}")
                try:
                    rows.append([float(value) for value in row])
                except ValueError as error:
                    raise ValueError(f"{path}:{line}: {error}") from None
        except StopIteration:
            raise ValueError(f"{path}: empty file, expected a header line") from None
        except UnicodeDecodeError as error:
            raise ValueError(f"{path}: not a text file (byte {error.start} is not "
                             f"{error.encoding}): expected a CSV table of crack jumps") from None
        except csv.Error as error:
            raise ValueError(f"{path}:{reader.line_num}: not a CSV table of crack jumps "
                             f"({error})") from None
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return validate_breaks({name: data[:, j] for j, name in enumerate(header)}, source=path)


def validate_breaks(table, source="events"):
    """Check a crack-jump table and return it as a dict of 1-D float arrays.

    ``table`` is any mapping from column name to array (a dict, a numpy
    structured array via its field names, a pandas DataFrame). Every column
    of :data:`COLUMNS` must be present; values must be finite, lengths
    positive, openings non-negative, times non-negative and sorted, the crack
    normals (nx, ny) unit vectors (to 1e-3: a table's rounding); if given,
    (tx, ty) must be unit vectors.
    """
    names = table.dtype.names if hasattr(table, "dtype") and table.dtype.names else table.keys()
    names = list(names)
    missing = [c for c in COLUMNS if c not in names]
    if missing:
        raise ValueError(f"{source}: missing column(s) {', '.join(missing)}; "
                         f"expected {', '.join(COLUMNS)}")
    has_direction = [c in names for c in DIRECTION_COLUMNS]
    if any(has_direction) and not all(has_direction):
        raise ValueError(f"{source}: give both tx and ty, or neither")
    keep = list(COLUMNS) + (list(DIRECTION_COLUMNS) if all(has_direction) else [])
    out = {}
    for name in keep:
        column = np.asarray(table[name], dtype=float).ravel()
        bad = np.flatnonzero(~np.isfinite(column))
        if bad.size:
            raise ValueError(f"{source}: column {name} has a non-finite value in row "
                             f"{bad[0] + 1} ({column[bad[0]]})")
        out[name] = column
    sizes = {len(v) for v in out.values()}
    if len(sizes) > 1:
        raise ValueError(f"{source}: columns have different lengths {sorted(sizes)}")
    _require(out["length_m"] > 0, source, "length_m must be positive")
    _require(out["opening_m"] >= 0, source, "opening_m must be non-negative")
    _require(out["t_s"] >= 0, source, "t_s must be non-negative")
    if out["t_s"].size > 1:
        _require(np.diff(out["t_s"]) >= 0, source, "t_s must be sorted in time order",
                 offset=1)
    # The normal gives the elastic crack's orientation and, without (tx, ty),
    # the jump's direction (jump_directions): a wrong one is no jump at all.
    crack_normals(out["nx"], out["ny"], source)
    if "tx" in out:
        norm = np.hypot(out["tx"], out["ty"])
        _require(np.abs(norm - 1.0) < 1e-6, source, "(tx, ty) must be a unit vector")
    return out


def _require(ok, source, message, offset=0):
    bad = np.flatnonzero(~ok)
    if bad.size:
        raise ValueError(f"{source}: {message} (row {bad[0] + 1 + offset} of {ok.size + offset})")


def jump_directions(table):
    """Unit direction (tx, ty) of each jump in the floe plane.

    From the table's tx, ty when present; otherwise perpendicular to the
    link (a jump opens the link, so it runs across it), turned to point in
    +x, the direction in which the project's floes crack away from their
    notch (docs/formats.md: the notch runs in from the left edge).
    """
    if "tx" in table:
        return table["tx"], table["ty"]
    tx, ty = -table["ny"], table["nx"]
    flip = (tx < 0) | ((tx == 0) & (ty < 0))
    return np.where(flip, -tx, tx), np.where(flip, -ty, ty)
