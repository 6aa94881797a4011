"""The size-effect study's yade-batch table: every row, read by YADE as
yade-batch reads it, is a valid floe of the study."""
import json
import pathlib
import subprocess

import pytest

from icefrac_study.table import output_folders, read_table

ROOT = pathlib.Path(__file__).resolve().parents[2]
TABLE = ROOT / "yade_scripts" / "sizes.table"

# In YADE, for each table line as yade-batch would pass it (YADE_BATCH=table:line):
# the checked FloeSpec that yade_scripts/floe.py would run.
READER = """
import json, os
from yade import utils
from icefloe.cli import spec_from_args
specs = []
for line in sorted(utils.TableParamReader({table!r}).paramDict()):
    os.environ["YADE_BATCH"] = "{table}:%d" % line
    specs.append(spec_from_args([], {{}}).as_dict())
open({out!r}, "w").write(json.dumps(specs))
"""


@pytest.fixture(scope="module")
def specs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("table")
    script = tmp / "read.py"
    script.write_text(READER.format(table=str(TABLE), out=str(tmp / "specs.json")))
    p = subprocess.run(["yade", "-n", "-x", str(script)], capture_output=True, text=True,
                       timeout=120, cwd=tmp)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return json.loads((tmp / "specs.json").read_text())


def test_every_row_is_a_valid_floe_with_the_studys_geometry(specs):
    assert len(specs) == len(read_table(TABLE).rows)
    assert sorted({s["size"] for s in specs}) == [3.0, 12.0, 30.0, 80.0]
    for size in (3.0, 12.0, 30.0, 80.0):
        assert len({s["seed"] for s in specs if s["size"] == size}) == 5
    for s in specs:
        assert s["notch"] == pytest.approx(s["size"] / 3)
        assert s["hydrophone"] == pytest.approx([s["size"] + 1.75, s["size"] / 2, 5.0])
        assert s["duration"] == 12.0
    outs = [s["out"] for s in specs]
    assert len(set(outs)) == len(outs)  # no two jobs write one folder
    # one material for the sizes that can hold it (see the table's comment)
    assert {(s["lmin"], s["lmax"]) for s in specs if s["size"] >= 12} == {(0.375, 0.75)}


def test_our_reader_finds_the_same_run_folders_as_yade(specs):
    folders = output_folders(read_table(TABLE), ".")
    assert [str(folder) for folder in folders.values()] == [s["out"] for s in specs]
