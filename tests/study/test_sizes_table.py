"""The size-effect study's yade-batch table: it parses, and every row is a valid floe."""
import ast
import json
import pathlib
import subprocess

import pytest

from icefloe.spec import FloeSpec
from icefrac_acoustics.report import read_batch_table

ROOT = pathlib.Path(__file__).resolve().parents[2]
TABLE = ROOT / "yade_scripts" / "sizes.table"


def rows():
    return read_batch_table(TABLE)


def spec(row):
    values = {k: ast.literal_eval(v) if k != "out" else v
              for k, v in row.items() if k != "description"}
    return FloeSpec(**values).check()


def test_every_row_is_a_valid_floe_with_the_studys_geometry():
    specs = [spec(row) for row in rows()]
    assert sorted({s.size for s in specs}) == [3.0, 12.0, 30.0, 80.0]
    for size in (3.0, 12.0, 30.0, 80.0):
        seeds = [s.seed for s in specs if s.size == size]
        assert len(set(seeds)) >= 3
    for s in specs:
        assert s.notch == pytest.approx(s.size / 3)
        assert s.hydrophone == pytest.approx([s.size + 1.75, s.size / 2, 5.0])
    outs = [s.out for s in specs]
    assert len(set(outs)) == len(outs)  # no two jobs write one folder
    # one material for the sizes that can hold it (see the table's comment)
    assert {(s.lmin, s.lmax) for s in specs if s.size >= 12} == {(0.75, 1.5)}


def test_yade_reads_the_table_as_we_do(tmp_path):
    script = tmp_path / "read.py"
    script.write_text("import json, sys\nfrom yade import utils\n"
                      f"d = utils.TableParamReader({str(TABLE)!r}).paramDict()\n"
                      f"open({str(tmp_path / 'rows.json')!r}, 'w').write("
                      "json.dumps([d[k] for k in sorted(d)]))\n")
    p = subprocess.run(["yade", "-n", "-x", str(script)], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads((tmp_path / "rows.json").read_text()) == rows()
