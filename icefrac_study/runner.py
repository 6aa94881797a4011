"""A study: every row of a ``yade-batch`` table as one Dask task.

The client (this module) reads the table, decides which rows to run, hands
each to the cluster as one task (:func:`icefrac_study.task.run_row`), writes
the run folders the tasks send back, retries rows whose YADE failed, keeps
``study.csv`` current and ends with the size-effect report of the complete
runs. Without a scheduler address it starts a ``LocalCluster`` of
single-threaded worker processes, one per core.

Every row is checked before the cluster starts, as the floe would check it
(:func:`icefrac_study.table.check_rows`), so that bad input costs no run.

A worker process that dies mid-row (killed, out of memory) is Dask's to
handle: the scheduler gives the row to another worker, up to
``distributed.scheduler.allowed-failures`` deaths (3 by default); past that
the row is reported failed. A row whose YADE fails is this module's to retry
(``retries`` more attempts), unless YADE refused its input (exit status 2),
which no retry cures. Every start of a row counts as an attempt, a start
whose worker died included (the worker announces each start), and the row's
log holds each.

SIGTERM stops a study as Ctrl-C does: the client says so, closes the cluster
(removing the scratch folders of the rows that were running) and leaves
``study.csv`` true of every row: ``complete``, ``failed``, ``stopped`` (it
had started) or ``not run``.
"""
from dataclasses import dataclass, field
import asyncio
import contextlib
import glob
import os
import pathlib
import shutil
import signal
import sys
import threading
import uuid

import dask
from distributed import Client, LocalCluster, wait
from distributed.scheduler import KilledWorker

from .ledger import read_ledger, write_ledger
from .progress import StudyProgress
from icefrac_acoustics.floerun import completion

from .runfolder import unpack
from .table import check_rows, output_folders, read_table
from .task import (START_TOPIC, CleanScratch, IgnoreInterrupt, RowJob, clean_scratch, run_row,
                   worker_check)

#: YADE's exit status for input it refuses before it writes anything.
BAD_INPUT = 2

# Dask's statistical profiler and monitors cost about 5 % of a core for an idle
# local cluster of two workers (measured: 0.046 CPU-s/s, 0.009 with these); a
# row is one wait on a subprocess, which the profiler cannot see into anyway.
QUIET_WORKERS = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.system-monitor.interval": "2s",
                 "distributed.admin.tick.interval": "1s",
                 "distributed.worker.memory.monitor-interval": "1s"}


@dataclass
class RowRun:
    """A row's course through the study."""

    row: object
    folder: pathlib.Path
    status: str = "not run"
    attempts: int = 0
    info: dict = None
    result: object = None
    message: str = ""
    kept: dict = field(default_factory=dict)
    starts: dict = field(default_factory=dict)   # start id -> its announcement
    logged: bool = False

    def record(self):
        result, info = self.result, self.info or {}
        results = info.get("results", {})
        kept = self.kept
        return {"description": self.row.description, "line": self.row.line,
                **self.row.values, "status": self.status, "attempts": self.attempts,
                "host": result.host if result else kept.get("host"),
                "worker": result.worker if result else kept.get("worker"),
                "wall_time_s": f"{result.wall_s:.2f}" if result else kept.get("wall_time_s"),
                "peak_memory_mib": (f"{result.peak_memory_mib:.0f}" if result
                                    else kept.get("peak_memory_mib")),
                "peak_load_n": results.get("peak_load_n"), "breaks": results.get("breaks"),
                "folder": str(self.folder), "message": self.summary()}

    def summary(self):
        """The message in one line: its first line and its last (YADE's own, for a
        failed run; the whole tail is in the row's log)."""
        lines = [line.strip() for line in self.message.splitlines() if line.strip()]
        if len(lines) > 1:
            return f"{lines[0].rstrip(':')}: {lines[-1]}"
        return lines[0] if lines else ""


@dataclass
class Study:
    """What a study run did: its rows, ``study.csv`` and the report."""

    rows: list
    folder: pathlib.Path
    ledger: pathlib.Path
    report: pathlib.Path = None
    report_error: str = ""

    def count(self, status):
        return sum(r.status == status for r in self.rows)


def run_study(table_path, out_root=".", *, scheduler=None, workers=None, retries=2,
              resume=False, overwrite=False, shared_fs=False, yade="yade", script=None,
              report=True, dashboard=True, stream=None, after=None):
    """Run every row of the table at ``table_path``; return a :class:`Study`.

    Rows write to their ``out`` value below ``out_root``, or to
    ``out_root/description``; ``study.csv``, ``logs/`` and ``report/`` go in
    the folder that holds all rows' folders. ``resume`` keeps the rows that
    are complete; without it a complete row folder stops the study before it
    starts, unless ``overwrite``. ``shared_fs``: the workers write the row
    folders in place (the same paths must reach the same disk on every
    machine) instead of sending them back. ``yade``, ``script``: the YADE
    command and floe script on the workers (default: the worker's own
    ``yade_scripts/floe.py``). ``after``: a function of a table row that
    gives what the worker does with the row's folder once its run is
    complete (:attr:`icefrac_study.task.RowJob.after`), or None.
    """
    stream = sys.stderr if stream is None else stream
    if retries < 0:
        raise ValueError(f"retries must be 0 or more, got {retries}")
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be 1 or more, got {workers}")
    if resume and overwrite:
        raise ValueError("resume and overwrite exclude each other")
    table = read_table(table_path)
    out_root = pathlib.Path(out_root)
    folders = output_folders(table, out_root)
    if script is None:  # another script's defaults are not known here; its YADE checks
        check_rows(table, folders)
    runs = [RowRun(row, folders[row.line]) for row in table.rows]
    study_dir = pathlib.Path(os.path.commonpath([r.folder.resolve().parent for r in runs]))
    ledger_path = study_dir / "study.csv"
    study = Study(runs, study_dir, ledger_path)
    _prepare_folders(runs, ledger_path, resume, overwrite, stream)
    todo = [r for r in runs if r.status != "complete"]
    print(f"study {table.path}: {len(runs)} rows, {len(runs) - len(todo)} complete already, "
          f"{len(todo)} to run; results in {study_dir}", file=stream)
    write_ledger(ledger_path, table.columns, [r.record() for r in runs])
    try:
        with _sigterm_as_interrupt():
            if todo:
                with dask.config.set(QUIET_WORKERS):
                    _run_rows(todo, table, out_root, runs, ledger_path, scheduler=scheduler,
                              workers=workers, retries=retries, shared_fs=shared_fs,
                              yade=yade, script=script, dashboard=dashboard, stream=stream,
                              after=after)
    except KeyboardInterrupt as stop:
        print(f"study: stopped by {str(stop) or 'SIGINT'}: "
              f"{study.count('complete')} complete, {study.count('failed')} failed, "
              f"{study.count('stopped')} stopped, {study.count('not run')} not run; "
              f"run again with --resume", file=stream)
        raise
    finally:  # also when interrupted: the ledger says which rows are done
        write_ledger(ledger_path, table.columns, [r.record() for r in runs])
    print(f"study: {study.count('complete')} complete, {study.count('failed')} failed; "
          f"wrote {ledger_path}", file=stream)
    if report:
        _report(study, stream)
    return study


def _prepare_folders(runs, ledger_path, resume, overwrite, stream):
    earlier = read_ledger(ledger_path)
    complete = []
    for run in runs:
        for leftover in run.folder.parent.glob(f".{glob.escape(run.folder.name)}.*-*"):
            shutil.rmtree(leftover, ignore_errors=True)  # a client killed while unpacking
        info, _ = completion(run.folder)
        if info is not None:
            complete.append((run, info))
    if complete and not (resume or overwrite):
        raise ValueError(f"{len(complete)} rows have complete runs already (first: "
                         f"{complete[0][0].folder}); pass --resume to keep them or "
                         "--overwrite to run them again")
    for run, info in complete:
        if resume:
            run.status, run.info = "complete", info
            run.kept = earlier.get((run.row.description, str(run.row.line)), {})
            run.attempts = int(run.kept.get("attempts") or 0)
            run.message = "complete before this study run (kept by --resume)"
        else:
            shutil.rmtree(run.folder)
    if overwrite and complete:
        print(f"study: removed {len(complete)} complete row folders (--overwrite)", file=stream)


def _connect(scheduler, workers, dashboard, stream):
    """A Dask client and the cluster this study started (None for a scheduler's)."""
    if scheduler:
        client = Client(scheduler, timeout="30s")
        cluster = None
        if "dashboard" not in client.scheduler_info().get("services", {}):
            problem = "the scheduler runs none"
        else:  # its HTTP port serves the dashboard only where bokeh is
            try:
                problem = client.run_on_scheduler(_dashboard_problem)
            except Exception:  # icefrac not importable there: it may still have one
                problem = ""
    else:
        problem = _dashboard_problem() if dashboard else "not asked for"
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None if problem else ":8787")
        client = Client(cluster)
        client.register_worker_plugin(IgnoreInterrupt())
    client.register_worker_plugin(CleanScratch())
    if not problem:
        print(f"study: Dask dashboard at {client.dashboard_link}", file=stream)
    elif dashboard:
        print(f"study: no Dask dashboard: {problem}", file=stream)
    return client, cluster


def _dashboard_problem():
    try:
        import distributed.dashboard.core  # noqa: F401 - imports bokeh, checks its version
    except ImportError as error:
        return (f"it needs bokeh ({' '.join(str(error).split())}); Debian 12 has no "
                "python3-bokeh: pip install 'bokeh>=2.4.2,<3' gives it")
    return ""


def _run_rows(todo, table, out_root, runs, ledger_path, *, scheduler, workers, retries,
              shared_fs, yade, script, dashboard, stream, after):
    client, cluster = _connect(scheduler, workers, dashboard, stream)
    progress = StudyProgress(len(runs), stream)
    token = uuid.uuid4().hex[:8]
    root = out_root.resolve()
    logs = ledger_path.parent / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    by_line = {run.row.line: run for run in todo}
    seen_events = 0

    def submit(run):
        run.status = "queued"
        target = run.folder.resolve()
        folder = str(target) if shared_fs else _relative_folder(target, root)
        job = RowJob(run.row.line, run.row.description, table.path.name, table.text, folder,
                     shared_fs, yade, None if script is None else str(script),
                     None if after is None else after(run.row), token)
        key = f"icefrac-row-{token}-{run.row.line}-{uuid.uuid4().hex[:6]}"
        return client.submit(run_row, job, key=key, pure=False)

    def note_starts():
        """Count the starts the workers announced since the last call."""
        nonlocal seen_events
        events = client.get_events(START_TOPIC)
        for _, start in events[seen_events:]:
            run = by_line.get(start.get("line")) if start.get("study") == token else None
            if run is not None and start["start"] not in run.starts:
                _note_start(run, start, logs)
        seen_events = len(events)

    pending = {}
    try:
        _check_workers(client, yade, script, stream)
        pending = {submit(run): run for run in todo}
        walls = []
        while pending:
            try:
                done, _ = wait(list(pending), timeout=1.0, return_when="FIRST_COMPLETED")
            except (TimeoutError, asyncio.TimeoutError):
                done = ()
            note_starts()
            for future in done:
                run = pending.pop(future)
                retry = _take(run, future, shared_fs, logs)
                future.release()
                if retry and run.attempts <= retries:
                    progress.event(f"  retry   {run.row.description} (attempt {run.attempts} "
                                   f"failed: {run.summary()})")
                    pending[submit(run)] = run
                    continue
                if run.status == "complete":
                    walls.append(run.result.wall_s)
                progress.event(_event_line(run))
                write_ledger(ledger_path, table.columns,
                             [r.record() for r in runs])
            running = _running(client, {f.key for f in pending})
            complete = sum(r.status == "complete" for r in runs)
            failed = sum(r.status == "failed" for r in runs)
            progress.status(complete, running, failed,
                            _time_left(walls, len(pending), client), force=bool(done))
    finally:
        progress.close()
        try:
            note_starts()
        except Exception:  # the scheduler is gone: the counts are what they were
            pass
        for run in pending.values():
            if run.status in ("queued", "running"):
                started = run.status == "running"
                run.status = "stopped" if started else "not run"
                run.message = ("started, then the study stopped before it finished" if started
                               else "the study stopped before it started")
        client.close()
        if cluster is not None:
            cluster.close()
            clean_scratch()  # what the closed cluster's rows were writing


def _note_start(run, start, logs):
    """A start of ``run`` announced by its worker: one more attempt; a start
    before it that gave no result had its worker die under it."""
    unfinished = [s for s in run.starts.values() if not s.get("ended")]
    for earlier in unfinished:
        earlier["ended"] = True
        _write_log(logs, run, earlier, "its worker died while running it (killed, or out of "
                                       "memory?); Dask gave the row to a worker again\n")
    run.attempts += 1
    run.starts[start["start"]] = dict(start, attempt=run.attempts)
    run.status = "running"


def _take(run, future, shared_fs, logs):
    """Record what an attempt gave; return whether another attempt may help."""
    try:
        result = future.result()
    except KilledWorker as error:
        for start in run.starts.values():
            if not start.get("ended"):
                start["ended"] = True
                _write_log(logs, run, start, "its worker died while running it\n")
        run.status = "failed"
        run.message = ("its worker died while running it more often than the scheduler allows "
                       f"(distributed.scheduler.allowed-failures): killed, or out of memory? "
                       f"({error})")
        return False
    except Exception as error:  # the task itself broke (e.g. icefrac missing on a worker)
        run.status, run.message = "failed", f"task error: {type(error).__name__}: {error}"
        return True
    run.result = result
    if result.start not in run.starts:  # its announcement not seen yet
        _note_start(run, {"start": result.start, "host": result.host, "worker": result.worker,
                          "pid": result.pid}, logs)
    start = run.starts[result.start]
    start["ended"] = True
    _write_log(logs, run, start, result.log(), result)
    if not result.complete:
        run.status, run.message = "failed", result.message
        return result.returncode != BAD_INPUT
    try:
        if shared_fs:
            info, reason = completion(run.folder)
            if info is None:
                raise ValueError(f"the worker finished it but the client does not see it: "
                                 f"{reason} (is the file system really shared?)")
        else:
            unpack(result.archive, run.folder)
            info, _ = completion(run.folder)
    except (ValueError, OSError) as error:
        run.status, run.message = "failed", str(error)
        return True
    run.status, run.info, run.message = "complete", info, result.message
    return False


def _write_log(logs, run, start, text, result=None):
    """One attempt in the row's log: a line saying which, then ``text``."""
    name = run.row.description.replace(os.sep, "_") + ".log"
    how = ("its worker died" if result is None else
           f"exit status {result.returncode}, {result.wall_s:.1f} s")
    with open(logs / name, "a" if run.logged else "w") as f:
        f.write(f"=== line {run.row.line}, attempt {start['attempt']}, {start.get('host')} "
                f"{start.get('worker')}, {how} ===\n")
        f.write(text)
    run.logged = True


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt("SIGTERM") in the main thread while
    the study runs, so that it stops as Ctrl-C stops it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt("SIGTERM")

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _event_line(run):
    if run.status == "complete":
        r = run.result
        return (f"  done    {run.row.description} on {r.host} in {r.wall_s:.1f} s "
                f"(attempt {run.attempts}) -> {run.folder}")
    return f"  FAILED  {run.row.description} after {_attempts(run.attempts)}: {run.summary()}"


def _relative_folder(target, root):
    """Where the worker writes, below its scratch folder: the folder relative to
    the out root (so run.json names it as a yade-batch run from there would)."""
    try:
        return str(target.relative_to(root))
    except ValueError:
        return str(pathlib.Path(*target.parts[1:]))


def _check_workers(client, yade, script, stream):
    try:
        problems = client.run(worker_check, yade, None if script is None else str(script))
    except Exception as error:  # a worker that cannot even import icefrac_study
        raise RuntimeError(f"a Dask worker cannot run rows ({type(error).__name__}: {error}); "
                           "run ./install.sh on every machine") from None
    bad = {address: problem for address, problem in problems.items() if problem}
    if bad:
        raise RuntimeError("Dask workers cannot run rows: "
                           + "; ".join(f"{a}: {p}" for a, p in bad.items()))
    if not problems:
        print("study: no workers yet; the rows wait for the first to join", file=stream)


def _running(client, keys):
    try:
        processing = client.processing()
        threads = client.nthreads()
    except (OSError, asyncio.TimeoutError):
        return 0
    return sum(min(sum(k in keys for k in tasks), threads.get(w, 1))
               for w, tasks in processing.items())


def _time_left(walls, rows_left, client):
    if not walls:
        return None
    threads = max(1, sum(client.nthreads().values()))
    return sum(walls) / len(walls) * rows_left / threads


def _report(study, stream):
    from .report import RunError, build_report
    complete = [r.folder for r in study.rows if r.status == "complete"]
    failed = [(r.folder, f"{r.status} after {_attempts(r.attempts)}: {r.summary()}")
              for r in study.rows if r.status != "complete"]
    try:
        study.report, _ = build_report(study.folder, study.folder / "report",
                                       folders=complete, failed=failed)
        print(f"study: report {study.report}", file=stream)
    except (RunError, ValueError, OSError) as error:
        study.report_error = str(error)
        print(f"study: no report: {error}", file=stream)


def _attempts(n):
    return f"{n} attempt" + ("" if n == 1 else "s")
