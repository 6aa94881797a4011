"""The size-effect report, built from short floe runs that the test makes itself."""
import json
import os
import pathlib
import shutil
import subprocess

import pytest

from icefrac_study import cli
from icefrac_study.report import RunError, build_report, load_run

ROOT = pathlib.Path(__file__).resolve().parents[2]
SIZES = (6.0, 12.0)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    if shutil.which("yade") is None:
        pytest.fail("yade is not installed: run ./install.sh")
    root = tmp_path_factory.mktemp("sizes")
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    for size in SIZES:
        out = root / f"{size:g}m_seed1"
        p = subprocess.run(["yade", "-n", "-x", str(ROOT / "yade_scripts" / "floe.py"),
                            "--size", str(size), "--lmin", "0.5", "--lmax", "1.0",
                            "--duration", "0.5", "--cod-rate", "5e-3", "--out", str(out)],
                           capture_output=True, text=True, cwd=root, env=env, timeout=300)
        assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return root


def test_report_from_short_runs_has_every_section_and_figure(runs, tmp_path):
    report, failures = build_report(runs, tmp_path / "report")
    assert failures == []
    text = report.read_text()
    for size in SIZES:
        run = load_run(runs / f"{size:g}m_seed1")
        row = [line for line in text.splitlines() if line.startswith(f"| {size:g} |")]
        assert len(row) == 1
        assert f"| {run.info['model']['particles']} |" in row[0]
        assert f"| {run.breaks['t_s'].size} |" in row[0]
        # the wall time is the run's own, not its stages summed with their total
        assert row[0].endswith(f"| {run.info['stages_s']['run_s']:.1f} |")
        assert (tmp_path / "report" / f"floe_{size:g}m.png").stat().st_size > 20000
    for figure in ("size_effect.png", "rms_sizes.png"):
        assert (tmp_path / "report" / figure).stat().st_size > 20000
    assert "## Failed runs\n\nNone." in text


def test_corrupt_and_missing_runs_are_reported_by_name(runs, tmp_path):
    root = tmp_path / "sizes"
    shutil.copytree(runs, root)
    (root / "12m_seed1" / "run.json").write_text("{not json")
    table = tmp_path / "sizes.table"
    table.write_text("# size-effect study\nsize seed out\n"
                     f"6 1 '{root / '6m_seed1'}'\n12 = '{root / '12m_seed1'}'\n"
                     f"30 = '{root / '30m_seed1'}'\n")
    status = cli.main(["report", str(root), "--out", str(tmp_path / "r"), "--table", str(table)])
    assert status == 1
    text = (tmp_path / "r" / "report.md").read_text()
    assert "12m_seed1/run.json: not valid JSON" in text
    assert "30m_seed1: no such run folder" in text


def test_unfinished_run_is_refused(runs, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(runs / "6m_seed1", folder)
    info = json.loads((folder / "run.json").read_text())
    info["status"] = "running"
    (folder / "run.json").write_text(json.dumps(info))
    with pytest.raises(RunError, match="status 'running', not 'complete'"):
        load_run(folder)


def test_no_runs_at_all_is_a_clear_error(tmp_path):
    with pytest.raises(RunError, match="no run folders"):
        build_report(tmp_path)
    with pytest.raises(SystemExit, match="no such folder"):
        cli.main(["report", str(tmp_path / "absent")])
