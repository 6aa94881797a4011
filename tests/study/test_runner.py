"""Studies on Dask: small floes (half a second of record) on a LocalCluster of two
workers, each row checked against the same row run alone with yade."""
import csv
import io
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import threading
import time

import psutil
import pytest

from icefrac_study.report import RunError, load_run
from icefrac_study.runfolder import completion
from icefrac_study.runner import run_study

ROOT = pathlib.Path(__file__).resolve().parents[2]
FLOE = ROOT / "yade_scripts" / "floe.py"
ROW = {"size": "6", "lmin": "0.5", "lmax": "1.0", "duration": "0.5", "cod_rate": "5e-3"}
SEEDS = (1, 2, 3)
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def write_table(path, seeds, bad=False):
    """A table of the small floe at ``seeds`` (row ``s<seed>``, folder ``runs/s<seed>``),
    and with ``bad`` a row whose lmin YADE refuses."""
    lines = ["# small floes", "description " + " ".join(ROW) + " seed out"]
    lines += [f"s{seed} " + " ".join(ROW.values()) + f" {seed} 'runs/s{seed}'" for seed in seeds]
    if bad:
        lines.append("bad " + " ".join({**ROW, "lmin": "-0.5"}.values()) + " 4 'runs/bad'")
    path.write_text("\n".join(lines) + "\n")
    return path


def floe_command(seed, out):
    options = [x for name, value in ROW.items() for x in ("--" + name.replace("_", "-"), value)]
    return ["yade", "-n", "-x", str(FLOE), *options, "--seed", str(seed), "--out", str(out)]


def counting_yade(folder):
    """A yade that notes each start (its --out) in folder/starts.log, then is yade."""
    wrapper = folder / "yade"
    wrapper.write_text(f"#!/bin/sh\necho \"$*\" >> {folder / 'starts.log'}\nexec yade \"$@\"\n")
    wrapper.chmod(0o755)
    return wrapper


def starts(folder):
    """The --out folder of each yade start the wrapper in ``folder`` saw."""
    log = folder / "starts.log"
    if not log.exists():
        return []
    return [line.split("--out ")[1].strip() for line in log.read_text().splitlines()]


def ledger(path):
    with open(path, newline="") as f:
        return {row["description"]: row for row in csv.DictReader(f)}


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """breaks.csv of each seed's row, run alone with yade (two at a time)."""
    if shutil.which("yade") is None:
        pytest.fail("yade is not installed: run ./install.sh")
    root = tmp_path_factory.mktemp("alone")
    result = {}
    for pair in (SEEDS[:2], SEEDS[2:]):
        procs = {seed: subprocess.Popen(floe_command(seed, root / f"s{seed}"), cwd=root, env=ENV,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
                 for seed in pair}
        for seed, p in procs.items():
            out, _ = p.communicate(timeout=300)
            assert p.returncode == 0, out.decode()[-2000:]
            result[seed] = (root / f"s{seed}" / "breaks.csv").read_bytes()
    assert len(result[1].splitlines()) > 3  # a few crack jumps, so equality means something
    return result


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """Three good rows and a bad one, one retry, on two local workers."""
    tmp = tmp_path_factory.mktemp("study")
    table = write_table(tmp / "small.table", SEEDS, bad=True)
    stream = io.StringIO()
    result = run_study(table, tmp / "root", workers=2, retries=1, yade=str(counting_yade(tmp)),
                       stream=stream)
    return tmp, table, result, stream.getvalue()


def test_every_row_completes_and_equals_the_row_run_alone(study, references):
    tmp, _, result, _ = study
    rows = ledger(tmp / "root" / "runs" / "study.csv")
    for seed in SEEDS:
        folder = tmp / "root" / "runs" / f"s{seed}"
        assert (folder / "breaks.csv").read_bytes() == references[seed]
        info = json.loads((folder / "run.json").read_text())
        assert info["status"] == "complete"
        assert info["parameters"]["out"] == f"runs/s{seed}"  # as yade-batch run from the root
        row = rows[f"s{seed}"]
        assert (row["status"], row["attempts"], row["seed"]) == ("complete", "1", str(seed))
        assert int(row["breaks"]) == len(references[seed].splitlines()) - 1
        assert float(row["peak_load_n"]) == info["results"]["peak_load_n"]
        assert float(row["wall_time_s"]) > 0 and float(row["peak_memory_mib"]) > 50
        assert row["host"] and row["worker"].startswith("tcp://")
    assert sorted(s for s in starts(tmp) if s != "runs/bad") == [f"runs/s{seed}" for seed in SEEDS]


def test_a_bad_row_fails_with_yades_message_and_the_others_complete(study):
    tmp, _, result, output = study
    row = ledger(tmp / "root" / "runs" / "study.csv")["bad"]
    assert (row["status"], row["attempts"]) == ("failed", "2")  # one retry
    assert "YADE exited with status 2" in row["message"]
    assert "floe: bad input: lmin" in row["message"]
    assert starts(tmp).count("runs/bad") == 2
    assert not (tmp / "root" / "runs" / "bad").exists()
    assert "floe: bad input: lmin" in (tmp / "root" / "runs" / "logs" / "bad.log").read_text()
    assert (result.count("complete"), result.count("failed")) == (3, 1)
    report = result.report.read_text()
    assert "| 6 | 3 |" in report  # three seeds of the 6 m floe in the table by size
    assert "runs/bad`: failed after 2 attempts: YADE exited with status 2: floe: bad input" in report
    assert "3/4 rows done, 0 running, 1 failed" in output
    assert "Dask dashboard at" in output or "no Dask dashboard: it needs bokeh" in output


def test_a_complete_row_stops_a_study_without_resume_before_any_yade(study):
    tmp, table, _, _ = study
    before = starts(tmp)
    with pytest.raises(ValueError, match="3 rows have complete runs already"):
        run_study(table, tmp / "root", workers=2, yade=str(tmp / "yade"), stream=io.StringIO())
    assert starts(tmp) == before


def test_a_worker_killed_during_a_row_still_yields_the_row(references, tmp_path):
    table = write_table(tmp_path / "two.table", SEEDS[:2])
    killed = {}

    def kill_the_worker_running_s1():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            for p in psutil.Process().children(recursive=True):
                try:
                    if "runs/s1" in p.cmdline() and p.create_time() < time.time() - 0.5:
                        killed.update(worker=p.parent().pid, yade=p)
                        os.kill(killed["worker"], signal.SIGKILL)
                        break
                except psutil.NoSuchProcess:
                    continue
            time.sleep(0.05)

    killer = threading.Thread(target=kill_the_worker_running_s1)
    killer.start()
    result = run_study(table, tmp_path, workers=2, retries=0, yade=str(counting_yade(tmp_path)),
                       report=False, stream=io.StringIO())
    killer.join()
    assert killed, "no YADE of row s1 was seen running"
    killed["yade"].wait(timeout=10)  # YADE died with its worker, it did not run on
    s1 = next(r for r in result.rows if r.row.description == "s1")
    assert s1.status == "complete" and s1.attempts == 1  # Dask's rescheduling, not a retry
    assert s1.result.pid != killed["worker"]
    assert starts(tmp_path).count("runs/s1") == 2
    for seed in SEEDS[:2]:
        assert (tmp_path / "runs" / f"s{seed}" / "breaks.csv").read_bytes() == references[seed]


def test_resume_runs_no_yade_for_complete_rows_and_redoes_a_killed_one(study, references,
                                                                       tmp_path):
    tmp, table, _, _ = study
    shutil.copytree(tmp / "root", tmp_path / "root")
    runs = tmp_path / "root" / "runs"
    kept = {name: (runs / "s1" / name).stat().st_mtime_ns for name in ("breaks.csv", "run.json")}
    shutil.rmtree(runs / "s2")
    shutil.rmtree(runs / "s3")
    # s2: a run killed halfway, which has written run.json and its "running" status
    p = subprocess.Popen(floe_command(2, runs / "s2"), cwd=tmp_path, env=ENV,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not (runs / "s2" / "run.json").exists() and p.poll() is None:
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait()
    info, reason = completion(runs / "s2")
    assert info is None and "status 'running'" in reason
    with pytest.raises(RunError, match="status is 'running'"):
        load_run(runs / "s2")

    yade = counting_yade(tmp_path)
    result = run_study(table, tmp_path / "root", workers=2, retries=0, resume=True,
                       shared_fs=True, yade=str(yade), report=False, stream=io.StringIO())
    assert sorted(starts(tmp_path)) == ["%s/runs/%s" % (tmp_path / "root", name)
                                        for name in ("bad", "s2", "s3")]
    assert {name: (runs / "s1" / name).stat().st_mtime_ns for name in kept} == kept
    rows = ledger(runs / "study.csv")
    assert (rows["s1"]["status"], rows["s1"]["attempts"]) == ("complete", "0")
    assert rows["s1"]["host"]  # kept from the earlier study.csv
    for seed in (2, 3):
        assert (rows[f"s{seed}"]["status"], rows[f"s{seed}"]["attempts"]) == ("complete", "1")
        assert (runs / f"s{seed}" / "breaks.csv").read_bytes() == references[seed]
    assert result.count("complete") == 3


def test_cli_on_a_separately_started_scheduler_and_workers(references, tmp_path):
    """The many-machines recipe on loopback: dask scheduler, dask worker, then run."""
    table = write_table(tmp_path / "one.table", SEEDS[:1])
    scheduler_file = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                                 env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        worker = subprocess.Popen(["dask", "worker", address, "--nthreads", "1",
                                   "--nworkers", "2", "--no-dashboard"], env=ENV, cwd=tmp_path,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        p = subprocess.run([sys.executable, "-m", "icefrac_study", "run", str(table),
                            "--scheduler", address, "--out-root", "root", "--no-report"],
                           cwd=tmp_path, env=ENV, capture_output=True, text=True, timeout=300)
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
                process.wait(timeout=30)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    assert "Dask dashboard at" in p.stderr or "no Dask dashboard: it needs bokeh" in p.stderr
    breaks = tmp_path / "root" / "runs" / "s1" / "breaks.csv"
    assert breaks.read_bytes() == references[1]
