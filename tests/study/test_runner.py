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
import tempfile
import threading
import time

import psutil
import pytest

from icefrac_study.report import RunError, load_run
from icefrac_acoustics.floerun import completion
from icefrac_study.runner import run_study
from icefrac_study.task import clean_scratch

ROOT = pathlib.Path(__file__).resolve().parents[2]
FLOE = ROOT / "yade_scripts" / "floe.py"
ROW = {"size": "6", "lmin": "0.5", "lmax": "1.0", "duration": "0.5", "cod_rate": "5e-3"}
SEEDS = (1, 2, 3)
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def _cmdline(process):
    """A process's command line, empty once it has gone (a child may exit
    between being listed and being read)."""
    try:
        return process.cmdline()
    except psutil.NoSuchProcess:
        return []


def write_table(path, seeds, bad=None):
    """A table of the small floe at ``seeds`` (row ``s<seed>``, folder ``runs/s<seed>``),
    and with ``bad`` (values over ROW's) a row ``bad`` after them."""
    lines = ["# small floes", "description " + " ".join(ROW) + " seed out"]
    lines += [f"s{seed} " + " ".join(ROW.values()) + f" {seed} 'runs/s{seed}'" for seed in seeds]
    if bad:
        lines.append("bad " + " ".join({**ROW, **bad}.values()) + " 4 'runs/bad'")
    path.write_text("\n".join(lines) + "\n")
    return path


#: A row that passes the spec's check but whose packing YADE refuses (exit 2):
#: a 3 m floe at 0.5 m has no particle on the notch faces for the jack.
NO_JACK = {"size": "3"}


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
    table = write_table(tmp / "small.table", SEEDS, bad=NO_JACK)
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


def test_a_row_yade_refuses_fails_at_once_and_the_others_complete(study):
    """Exit status 2, bad input: no retry can cure it, so none is made."""
    tmp, _, result, output = study
    row = ledger(tmp / "root" / "runs" / "study.csv")["bad"]
    assert (row["status"], row["attempts"]) == ("failed", "1")
    assert "YADE exited with status 2" in row["message"]
    assert "floe: bad input: jack_length" in row["message"]
    assert starts(tmp).count("runs/bad") == 1
    assert not (tmp / "root" / "runs" / "bad").exists()
    log = (tmp / "root" / "runs" / "logs" / "bad.log").read_text()
    assert log.count("=== line 6, attempt 1, ") == 1 and "floe: bad input: jack_length" in log
    assert (result.count("complete"), result.count("failed")) == (3, 1)
    report = result.report.read_text()
    assert "| 6 | 3 |" in report  # three seeds of the 6 m floe in the table by size
    assert ("runs/bad`: failed after 1 attempt: YADE exited with status 2: floe: bad input"
            in report)
    assert "3/4 rows done, 0 running, 1 failed" in output
    assert "Dask dashboard at" in output or "no Dask dashboard: it needs bokeh" in output


@pytest.mark.parametrize("bad, message", [
    ({"lmin": "-0.5"}, r"bad.table:4: lmin: must be a positive number, got -0.5"),
    ({"duration": "1e400"}, r"bad.table:4: duration: must be a positive number, got inf"),
    ({"lmax": "0.4"}, r"bad.table:4: lmin: 0.5 m must be less than lmax = 0.4 m"),
    ({"size": "'3'"}, r"bad.table:4: size: must be a positive number, got '3'")])
def test_every_row_is_checked_before_the_cluster_starts(tmp_path, bad, message):
    table = write_table(tmp_path / "bad.table", SEEDS[:1], bad=bad)
    with pytest.raises(ValueError, match=message):
        run_study(table, tmp_path / "root", workers=1, yade=str(counting_yade(tmp_path)),
                  stream=io.StringIO())
    assert starts(tmp_path) == [] and not (tmp_path / "root").exists()


def test_a_column_that_names_no_parameter_is_refused_naming_the_header_line(tmp_path):
    table = tmp_path / "typo.table"
    table.write_text("# sizes\n\nsize seeed\n6 1\n")
    with pytest.raises(ValueError, match=r"typo.table:3: column\(s\) seeed name no floe "
                                         r"parameter"):
        run_study(table, tmp_path / "root", workers=1, stream=io.StringIO())
    assert not (tmp_path / "root").exists()


def test_a_complete_row_stops_a_study_without_resume_before_any_yade(study):
    tmp, table, _, _ = study
    before = starts(tmp)
    with pytest.raises(ValueError, match="3 rows have complete runs already"):
        run_study(table, tmp / "root", workers=2, yade=str(tmp / "yade"), stream=io.StringIO())
    assert starts(tmp) == before


def test_a_worker_killed_during_a_row_still_yields_the_row(references, tmp_path, monkeypatch):
    """Dask gives the row to a worker again: a second attempt, both in the log;
    the killed attempt's scratch folder does not stay behind."""
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setenv("TMPDIR", str(scratch))    # the workers' temporary folder
    monkeypatch.setattr(tempfile, "tempdir", None)  # and the client's, found again
    table = write_table(tmp_path / "two.table", SEEDS[:2])
    killed = {}

    def kill_the_worker_running_s1():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            for p in psutil.Process().children(recursive=True):
                try:
                    # only once the wrapper has noted the start: on a loaded
                    # machine its shell may not have run its echo 0.5 s after
                    # it was made, and a start killed unnoted is not counted
                    if "runs/s1" in p.cmdline() and p.create_time() < time.time() - 0.5 \
                            and "runs/s1" in starts(tmp_path):
                        killed.update(worker=p.parent().pid, yade=p,
                                      scratch=list(scratch.glob("icefrac-line3-*")))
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
    assert s1.status == "complete" and s1.attempts == 2  # Dask's rescheduling, no retry
    assert s1.result.pid != killed["worker"]
    assert starts(tmp_path).count("runs/s1") == 2
    log = (tmp_path / "runs" / "logs" / "s1.log").read_text()
    assert "=== line 3, attempt 1, " in log and "its worker died ===" in log
    assert "=== line 3, attempt 2, " in log and "exit status 0" in log
    assert killed["scratch"] and list(scratch.glob("icefrac-line*")) == []
    for seed in SEEDS[:2]:
        assert (tmp_path / "runs" / f"s{seed}" / "breaks.csv").read_bytes() == references[seed]


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_stops_a_study_leaving_every_row_told_and_no_scratch(tmp_path, stop):
    """The client says so; study.csv has the running row stopped after one
    attempt and the queued one not run; no scratch folder and no YADE stay."""
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    table = write_table(tmp_path / "two.table", SEEDS[:2])
    p = subprocess.Popen([sys.executable, "-m", "icefrac_study", "run", str(table),
                          "--workers", "1", "--yade", str(counting_yade(tmp_path)),
                          "--out-root", str(tmp_path / "root"), "--no-report"],
                         env=dict(ENV, TMPDIR=str(scratch)), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         # a test runner's worker may ignore SIGINT, and its children with it
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    yades = []
    while not yades and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.1)
        yades = [c for c in psutil.Process(p.pid).children(recursive=True)
                 if "runs/s1" in " ".join(_cmdline(c))]
    assert yades, "no YADE of row s1 was seen running"
    time.sleep(1.0)
    assert list(scratch.glob("icefrac-line3-*"))
    p.send_signal(stop)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 1 and f"study: stopped by {stop.name}" in err
    rows = ledger(tmp_path / "root" / "runs" / "study.csv")
    assert (rows["s1"]["status"], rows["s1"]["attempts"]) == ("stopped", "1")
    assert (rows["s2"]["status"], rows["s2"]["attempts"]) == ("not run", "0")
    _, alive = psutil.wait_procs(yades, timeout=30)
    assert alive == []
    assert list(scratch.glob("icefrac-line*")) == []


def test_scratch_folders_of_workers_gone_are_cleaned(tmp_path):
    gone = subprocess.Popen(["true"])
    gone.wait()
    stale = tmp_path / f"icefrac-line3-pid{gone.pid}-abc"
    mine = tmp_path / f"icefrac-line4-pid{os.getpid()}-def"
    other = tmp_path / "icefrac-line5-xyz"   # not named by a worker of a study
    for folder in (stale, mine, other):
        (folder / "runs").mkdir(parents=True)
    assert clean_scratch(tmp_path) == 1
    assert not stale.exists() and mine.exists() and other.exists()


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
    with pytest.raises(RunError, match="status 'running', not 'complete'"):
        load_run(runs / "s2")

    yade = counting_yade(tmp_path)
    result = run_study(table, tmp_path / "root", workers=2, retries=0, resume=True,
                       shared_fs=True, yade=str(yade), report=False, stream=io.StringIO())
    assert sorted(starts(tmp_path)) == ["%s/runs/%s" % (tmp_path / "root", name)
                                        for name in ("bad", "s2", "s3")]
    assert {name: (runs / "s1" / name).stat().st_mtime_ns for name in kept} == kept
    rows = ledger(runs / "study.csv")
    assert (rows["s1"]["status"], rows["s1"]["attempts"]) == ("complete", "1")
    assert rows["s1"]["host"]  # kept from the earlier study.csv, as its attempts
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
