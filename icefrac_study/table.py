"""``yade-batch`` parameter tables, read as YADE reads them.

The format is YADE's (``yade.utils.TableParamReader``, used by ``yade-batch``
and by ``readParamsFromTable`` inside each job):

- ``#`` starts a comment, anywhere on a line; blank lines are skipped but
  keep their number: a row is known by its line number in the file;
- the first line left names the columns; values are blank-separated words,
  kept as text (YADE evaluates each as Python in the job, so a folder is a
  quoted string, ``'out/sizes/3m_seed1'``);
- ``=`` repeats the value of the row above;
- without a ``description`` column, a row's description is
  ``name=value,...`` over the columns whose name ends in ``!`` (all columns
  when none does), with quotes taken out and ``__line=N__`` appended when it
  repeats an earlier row's; the ``!`` is dropped from the column names.

Where YADE's reader would silently run something else than the table says,
this one stops with a message instead: a row with more or fewer values than
columns, ``=`` on the first row (YADE takes the last row's value), a last
line without its newline (YADE drops its last character), a ``!`` column
name beside a ``description`` column (YADE then keeps the ``!`` in the
name), and yade-batch's job-control columns (``!THREADS``, ``!EXEC``, …),
which a study on Dask has no use for.
"""
from dataclasses import dataclass
import math
import pathlib
import re

_COMMENT = re.compile(r"\s*#.*")


@dataclass(frozen=True)
class TableRow:
    """One row: its line number in the file, description and values (text)."""

    line: int
    description: str
    values: dict

    def value(self, name):
        """The row's value of column ``name`` as YADE's job sees it: the text
        evaluated as Python with :mod:`math`'s names in scope."""
        return evaluate(self.values[name])


@dataclass(frozen=True)
class BatchTable:
    """A parsed table: its file, its text (sent as is to the workers, whose
    YADE reads its row from it) and its rows in file order."""

    path: pathlib.Path
    text: str
    columns: tuple
    rows: tuple
    header_line: int = 1


def evaluate(text):
    """A table value as ``readParamsFromTable`` makes it: ``eval`` in
    :mod:`math`'s namespace (so ``2*pi`` and ``'out/a'`` both work)."""
    return eval(text, dict(vars(math)))  # noqa: S307 - YADE evaluates the same text


def read_table(path):
    """Read a ``yade-batch`` table; raise ``ValueError`` naming the bad line."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise ValueError(f"{path}: cannot read the table ({error.strerror})") from None
    return parse_table(text, path)


def parse_table(text, path="<table>"):
    """Parse the text of a table (see :func:`read_table`)."""
    path = pathlib.Path(path)
    lines = text.splitlines(keepends=True)
    usable = []
    for number, raw in enumerate(lines, start=1):
        content = _COMMENT.sub("", raw.rstrip("\n"))
        if not content.strip():
            continue
        if not raw.endswith("\n") and _COMMENT.sub("", raw[:-1]) != content:
            raise ValueError(f"{path}:{number}: the last line has no newline at its end, "
                             "and YADE's reader would drop its last character; "
                             "end the file with a newline")
        usable.append((number, content.split()))
    if not usable:
        raise ValueError(f"{path}: no column names and no rows")
    (_, headings), rows_words = usable[0], usable[1:]
    if not rows_words:
        raise ValueError(f"{path}: column names but no rows")
    controls = [h for h in headings if h.startswith("!")]
    if controls:
        raise ValueError(f"{path}: yade-batch's job-control columns {', '.join(controls)} "
                         "are not supported: each row runs as one single-threaded YADE "
                         "in a Dask task")
    has_description = "description" in headings
    if has_description:
        banged = [h for h in headings if h.endswith("!")]
        if banged:
            raise ValueError(f"{path}: column {banged[0]!r} beside a 'description' column: "
                             "YADE keeps the '!' in the name then, and no parameter is "
                             f"named {banged[0]!r}; drop the '!'")
        columns = tuple(headings)
        naming = ()
    else:
        naming = tuple(h[:-1] for h in headings if h.endswith("!")) or tuple(headings)
        columns = tuple(h[:-1] if h.endswith("!") else h for h in headings)
    if len(set(columns)) != len(columns):
        raise ValueError(f"{path}: a column name appears twice: {' '.join(headings)}")

    rows, previous, seen = [], None, set()
    for number, words in rows_words:
        if len(words) != len(columns):
            raise ValueError(f"{path}:{number}: {len(words)} values for {len(columns)} "
                             f"columns ({' '.join(columns)})")
        values = {}
        for name, word in zip(columns, words):
            if word == "=":
                if previous is None:
                    raise ValueError(f"{path}:{number}: '=' in column {name!r} with no "
                                     "row above to repeat")
                word = previous[name]
            values[name] = word
        previous = dict(values)
        if has_description:
            description = values.pop("description")
        else:
            description = ",".join(f"{name}={values[name]}" for name in naming)
            description = description.replace("'", "").replace('"', "")
            if description in seen:
                description += f"__line={number}__"
            seen.add(description)
        rows.append(TableRow(number, description, values))
    return BatchTable(path, text, tuple(c for c in columns if c != "description"),
                      tuple(rows), usable[0][0])


def output_folders(table, out_root):
    """Each row's output folder: its ``out`` value below ``out_root``, or
    ``out_root/description`` when the table has no ``out`` column.

    Raises ``ValueError`` when an ``out`` value is not a string as YADE would
    evaluate it, or when two rows would write one folder.
    """
    out_root = pathlib.Path(out_root)
    folders = {}
    for row in table.rows:
        if "out" in row.values:
            try:
                out = row.value("out")
            except Exception as error:  # whatever YADE's eval would raise, it would fail
                raise ValueError(f"{table.path}:{row.line}: out {row.values['out']!r} is not a "
                                 f"Python value ({type(error).__name__}: {error}); "
                                 "quote a folder: 'out/run1'") from None
            if not isinstance(out, str) or not out:
                raise ValueError(f"{table.path}:{row.line}: out {row.values['out']!r} is not a "
                                 "folder name; quote it: 'out/run1'")
        else:
            out = row.description
        folders[row.line] = out_root / out
    by_folder = {}
    for line, folder in folders.items():
        by_folder.setdefault(folder.resolve(), []).append(line)
    for lines in by_folder.values():
        if len(lines) > 1:
            raise ValueError(f"{table.path}: lines {', '.join(map(str, lines))} would all "
                             f"write {folders[lines[0]]}")
    return folders


def check_rows(table, folders):
    """Check every row as ``yade_scripts/floe.py`` would before its run starts
    (:meth:`icefloe.spec.FloeSpec.check`, the table's values over FloeSpec's
    defaults, ``folders`` the rows' output folders, :func:`output_folders`);
    raise ``ValueError`` naming ``path:line`` of the first row it would refuse.

    What only a row's packing reveals (a jack with no face particle) is left
    to the row's YADE, which refuses it at once with exit status 2.
    """
    from icefloe.spec import FloeSpec, spec_field_names
    known = set(spec_field_names())
    unknown = [name for name in table.columns if name not in known]
    if unknown:
        raise ValueError(f"{table.path}:{table.header_line}: column(s) {', '.join(unknown)} "
                         "name no floe parameter (a FloeSpec field, see "
                         "yade_scripts/icefloe/spec.py)")
    for row in table.rows:
        values = {}
        for name in table.columns:
            try:
                values[name] = row.value(name)
            except Exception as error:  # whatever YADE's eval would raise, it would fail
                raise ValueError(f"{table.path}:{row.line}: {name} {row.values[name]!r} is not "
                                 f"a Python value ({type(error).__name__}: {error})") from None
        values["out"] = str(folders[row.line])
        try:
            FloeSpec(**values).check()
        except (ValueError, TypeError) as error:
            raise ValueError(f"{table.path}:{row.line}: {error}") from None
