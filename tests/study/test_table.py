"""yade-batch tables read as YADE's own reader (yade.utils.TableParamReader)
reads them, checked inside YADE; and what YADE would silently get wrong, refused."""
import json
import pathlib
import subprocess

import pytest

from icefrac_study.table import output_folders, parse_table, read_table

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPO_TABLES = sorted(ROOT.glob("yade_scripts/*.table"))

# Tables with each feature of the format: '=' (also twice in a row and in the
# description column), quoted values, comments after values and on their own,
# blank lines, names ending in '!', a description made from them and repeated,
# a description made from all columns, expressions.
FEATURES = {
    "bangs.table": "# a study\nsize! lmin seed!\n3 0.1 1   # first\n= = 2\n\n"
                   "# between rows\n= 0.2 =\n12 = 1\n",
    "plain.table": "size out\n6 'runs/a'\n12 \"runs/c\"\n= 2*pi\n",
    "described.table": "description size seed\nx 3 1\n= = 2\ny 2**3 =\n",
}
# What YADE's reader gets wrong without a word: the last character of a last
# line with no newline, '=' on the first row (YADE takes the last row's value),
# a '!' kept in the column name beside a description column.
TRAPS = {
    "no_newline.table": "size seed\n3 1\n3 12",
    "first_equals.table": "size seed\n= 1\n3 2\n",
    "bang_and_description.table": "description size!\nx 3\n",
}

READER = """
import json, sys
from yade import utils
tables = json.load(open(sys.argv[1]))
out = {}
for path in tables:
    out[path] = {str(line): row for line, row in utils.TableParamReader(path).paramDict().items()}
json.dump(out, open(sys.argv[2], "w"))
"""


@pytest.fixture(scope="module")
def yade_reads(tmp_path_factory):
    """Every table as YADE's reader gives it: {path: {line: {column: value}}}."""
    tmp = tmp_path_factory.mktemp("tables")
    paths = [str(p) for p in REPO_TABLES]
    for name, text in {**FEATURES, **TRAPS}.items():
        (tmp / name).write_text(text)
        paths.append(str(tmp / name))
    (tmp / "tables.json").write_text(json.dumps(paths))
    (tmp / "read.py").write_text(READER)
    p = subprocess.run(["yade", "-n", "-x", str(tmp / "read.py"), str(tmp / "tables.json"),
                        str(tmp / "rows.json")], capture_output=True, text=True, timeout=120,
                       cwd=tmp)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return tmp, json.loads((tmp / "rows.json").read_text())


def _ours(path):
    return {str(row.line): {**row.values, "description": row.description}
            for row in read_table(path).rows}


def test_repository_tables_read_as_yade_reads_them(yade_reads):
    _, rows = yade_reads
    assert REPO_TABLES, "no yade-batch table in yade_scripts/"
    for path in REPO_TABLES:
        assert _ours(path) == rows[str(path)], path


@pytest.mark.parametrize("name", sorted(FEATURES))
def test_every_feature_of_the_format_reads_as_yade_reads_it(yade_reads, name):
    tmp, rows = yade_reads
    assert _ours(tmp / name) == rows[str(tmp / name)]


def test_the_features_mean_what_the_format_says(yade_reads):
    tmp, _ = yade_reads
    bangs = read_table(tmp / "bangs.table")
    assert [r.line for r in bangs.rows] == [3, 4, 7, 8]
    assert [r.values["size"] for r in bangs.rows] == ["3", "3", "3", "12"]
    assert [r.values["lmin"] for r in bangs.rows] == ["0.1", "0.1", "0.2", "0.2"]
    assert [r.description for r in bangs.rows] == [
        "size=3,seed=1", "size=3,seed=2", "size=3,seed=2__line=7__", "size=12,seed=1"]
    plain = read_table(tmp / "plain.table")
    assert plain.rows[1].value("out") == "runs/c"
    assert plain.rows[2].value("out") == pytest.approx(6.283185307179586)
    assert [r.description for r in read_table(tmp / "described.table").rows] == ["x", "x", "y"]


def test_what_yade_would_get_wrong_is_refused(yade_reads):
    tmp, rows = yade_reads
    # YADE's reader, as yade-batch would run it:
    assert rows[str(tmp / "no_newline.table")]["3"]["seed"] == "1"   # not 12
    assert rows[str(tmp / "first_equals.table")]["2"]["size"] == "3"  # the last row's
    assert "size!" in rows[str(tmp / "bang_and_description.table")]["2"]
    with pytest.raises(ValueError, match=r"no_newline.table:3: .*no newline"):
        read_table(tmp / "no_newline.table")
    with pytest.raises(ValueError, match=r"first_equals.table:2: '=' in column 'size'"):
        read_table(tmp / "first_equals.table")
    with pytest.raises(ValueError, match=r"'size!' beside a 'description' column"):
        read_table(tmp / "bang_and_description.table")


def test_a_last_line_without_newline_is_fine_when_only_its_comment_loses_a_character():
    table = parse_table("size seed\n3 12 # c")
    assert table.rows[0].values == {"size": "3", "seed": "12"}


def test_ragged_rows_empty_tables_and_job_control_columns_are_refused():
    with pytest.raises(ValueError, match=r"t:2: 1 values for 2 columns"):
        parse_table("size seed\n3\n", "t")
    with pytest.raises(ValueError, match="column names but no rows"):
        parse_table("# only\nsize seed\n", "t")
    with pytest.raises(ValueError, match="no column names and no rows"):
        parse_table("# nothing\n\n", "t")
    with pytest.raises(ValueError, match=r"job-control columns !THREADS"):
        parse_table("size !THREADS\n3 2\n", "t")


def test_output_folders_follow_out_or_description(tmp_path):
    with_out = parse_table("description size out\na 3 'runs/x'\nb 4 'runs/y'\n")
    assert output_folders(with_out, tmp_path) == {2: tmp_path / "runs/x", 3: tmp_path / "runs/y"}
    without = parse_table("size seed\n3 1\n= 2\n")
    assert list(output_folders(without, tmp_path).values()) == [
        tmp_path / "size=3,seed=1", tmp_path / "size=3,seed=2"]


def test_unquoted_and_shared_output_folders_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r":2: out 'runs/x' is not a Python value"):
        output_folders(parse_table("size out\n3 runs/x\n"), tmp_path)
    with pytest.raises(ValueError, match=r"out '12' is not a folder name"):
        output_folders(parse_table("size out\n3 12\n"), tmp_path)
    with pytest.raises(ValueError, match=r"lines 2, 3 would all write"):
        output_folders(parse_table("size out\n3 'r/a'\n4 'r/./a'\n"), tmp_path)
