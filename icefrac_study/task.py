"""One table row as one floe run, on a Dask worker: YADE in a subprocess.

The row reaches YADE as ``yade-batch`` hands it to a job: the table's text in
a file, ``YADE_BATCH=<table>:<line>`` in the environment, and the script reads
its row with YADE's own ``readParamsFromTable``; only the output folder comes
from the command line (``--out``, which the floe's options put above the
table's). Nothing of YADE is imported here.

The task is idempotent: every attempt starts from nothing in a scratch folder
of its own (or, with a shared file system, in the emptied target), so a task
that Dask starts again after its worker died repeats the run from the start.
YADE dies with the thread that started it (Linux's parent-death signal), so a
killed worker leaves no YADE behind writing a folder.  A scratch folder's name
holds its worker's process id (``icefrac-line<N>-pid<P>-…`` in the temporary
folder); one whose worker is gone is removed by :func:`clean_scratch`, which
every worker calls when it starts (:class:`CleanScratch`) and a study's
client calls when it has closed its local cluster.

Each start of a row is announced to the client (an event of topic
:data:`START_TOPIC`, with a start id that the row's :class:`RowResult` carries
too), so that the client counts every start, also one whose worker died.
"""
from dataclasses import dataclass
import ctypes
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import uuid
import zlib

from distributed.diagnostics.plugin import WorkerPlugin

from icefrac_acoustics.floerun import completion

from .runfolder import pack

LOG_TAIL_LINES = 15
#: The topic of the events that announce each start of a row.
START_TOPIC = "icefrac-row-start"
SCRATCH_PREFIX = "icefrac-line"
_SCRATCH = re.compile(re.escape(SCRATCH_PREFIX) + r"\d+-pid(\d+)-")
_PR_SET_PDEATHSIG = 1
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform.startswith("linux") else None


@dataclass(frozen=True)
class RowJob:
    """What a worker needs to run one row.

    ``folder`` is where the run writes: relative to the attempt's scratch
    folder (the client gets the files back), or, with ``shared_fs``, an
    absolute path the workers share with the client. ``script`` None means
    ``yade_scripts/floe.py`` of the icefrac installed on the worker.
    ``after``, if given, is called with the run's folder once the run is
    complete, before the folder is sent back (a picklable callable: what a
    study does with each run on the worker, e.g. a record and its features);
    if it raises, the attempt fails with its message.  ``study`` names the
    study run, in the row's start events.
    """

    line: int
    description: str
    table_name: str
    table_text: str
    folder: str
    shared_fs: bool = False
    yade: str = "yade"
    script: str = None
    after: object = None
    study: str = ""


@dataclass(frozen=True)
class RowResult:
    """What came of one attempt. ``start`` is the id of its start (as
    announced); ``archive`` holds the run folder as tar.gz bytes (None with a
    shared file system or when the run failed); ``log_z`` YADE's whole
    output, zlib-compressed; ``after_s`` the wall time of the job's ``after``
    (included in ``wall_s``)."""

    line: int
    start: str
    complete: bool
    returncode: int
    message: str
    host: str
    worker: str
    pid: int
    wall_s: float
    peak_memory_mib: float
    log_z: bytes
    archive: bytes = None
    after_s: float = 0.0

    def log(self):
        return zlib.decompress(self.log_z).decode(errors="replace")


def default_script():
    """``yade_scripts/floe.py`` beside this package (its checkout)."""
    return pathlib.Path(__file__).resolve().parents[1] / "yade_scripts" / "floe.py"


def worker_check(yade="yade", script=None):
    """What a worker lacks to run rows (empty when nothing), for an early error."""
    problems = []
    if shutil.which(yade) is None:
        problems.append(f"no {yade!r} on PATH")
    script = pathlib.Path(script) if script else default_script()
    if not script.is_file():
        problems.append(f"no floe script at {script}")
    return "; ".join(problems)


def clean_scratch(folder=None):
    """Remove the scratch folders in ``folder`` (the temporary folder) whose
    worker process is gone; return how many."""
    folder = pathlib.Path(folder or tempfile.gettempdir())
    removed = 0
    for path in folder.glob(SCRATCH_PREFIX + "*"):
        match = _SCRATCH.match(path.name)
        if match and path.is_dir() and not _alive(int(match.group(1))):
            shutil.rmtree(path, ignore_errors=True)
            removed += 1
    return removed


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True   # someone else's process
    return True


class CleanScratch(WorkerPlugin):
    """Removes, when a worker starts, the scratch folders that workers gone
    (killed, or stopped with their cluster) left on its machine."""

    name = "icefrac-clean-scratch"

    def setup(self, worker):
        clean_scratch()


class IgnoreInterrupt(WorkerPlugin):
    """Makes a local worker process deaf to Ctrl-C, which the terminal sends to
    the client's whole process group: the client then closes the cluster in
    order instead of each worker dying with its own traceback."""

    name = "icefrac-ignore-interrupt"

    def setup(self, worker):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_row(job):
    """Run one row; return a :class:`RowResult` (failures are results too)."""
    start = time.perf_counter()
    start_id = uuid.uuid4().hex
    _announce(job, start_id)
    scratch = pathlib.Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{job.line}-pid{os.getpid()}-"))
    try:
        table = scratch / job.table_name
        table.write_text(job.table_text)
        out = pathlib.Path(job.folder)
        if job.shared_fs and out.exists():
            shutil.rmtree(out)  # an earlier, unfinished attempt's files
        script = job.script or str(default_script())
        command = [job.yade, "--threads=1", "-n", "-x", script, "--out", str(out)]
        env = dict(os.environ, YADE_BATCH=f"{table}:{job.line}", DISPLAY="")
        # Dask's nanny sets this for the worker's own memory; in YADE it only
        # costs system time (measured: 0.2 s of 4 s per short row)
        env.pop("MALLOC_TRIM_THRESHOLD_", None)
        log_path = scratch / "yade.log"
        returncode, peak_mib = _run(command, scratch, env, log_path)
        log = log_path.read_bytes()
        folder = out if out.is_absolute() else scratch / out
        info, reason = completion(folder)
        archive, after_s, after_error = None, 0.0, None
        if info is not None and job.after is not None:
            clock = time.perf_counter()
            try:
                job.after(folder)
            except Exception as error:  # the run is good, what was made of it is not
                info, after_error = None, f"{type(error).__name__}: {error}"
            after_s = time.perf_counter() - clock
        if info is not None:
            message = "" if returncode == 0 else f"complete, then YADE exited {_exit(returncode)}"
            if not job.shared_fs:
                archive = pack(folder)
        elif after_error is not None:
            message = f"YADE completed the run, then the study's step after it failed: " \
                      f"{after_error}"
        elif returncode != 0:
            message = f"YADE exited {_exit(returncode)}:\n{_tail(log)}"
        else:
            message = f"YADE exited 0 but the run is not complete ({reason}):\n{_tail(log)}"
        return RowResult(job.line, start_id, info is not None, returncode, message,
                         socket.gethostname(), _worker_address(), os.getpid(),
                         time.perf_counter() - start, peak_mib, zlib.compress(log), archive,
                         after_s)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _run(command, cwd, env, log_path):
    """Run ``command`` with its output in ``log_path``; return (exit code, peak RSS MiB)."""
    parent = os.getpid()

    def prepare_child():
        if _LIBC is not None:
            _LIBC.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent:  # the worker died before the signal was armed
            os._exit(1)
        # Ctrl-C at a terminal reaches its whole process group: the study stops
        # its workers, and YADE dies with its own (above)
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    with open(log_path, "wb") as log:
        try:
            process = subprocess.Popen(command, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                                       stdout=log, stderr=subprocess.STDOUT,
                                       preexec_fn=prepare_child)
        except OSError as error:
            log.write(f"cannot start {command[0]}: {error}\n".encode())
            return 127, 0.0
        # wait4 gives this child's own peak memory (getrusage would give all children's)
        _, status, usage = os.wait4(process.pid, 0)
        process.returncode = os.waitstatus_to_exitcode(status)
    return process.returncode, usage.ru_maxrss / 1024.0


def _exit(returncode):
    if returncode < 0:
        try:
            return f"on signal {signal.Signals(-returncode).name}"
        except ValueError:
            return f"on signal {-returncode}"
    return f"with status {returncode}"


def _tail(log):
    lines = log.decode(errors="replace").rstrip().splitlines()
    return "\n".join(lines[-LOG_TAIL_LINES:])


def _announce(job, start_id):
    """Tell the client that this row starts here now (nothing off a Dask worker)."""
    try:
        from distributed import get_worker
        worker = get_worker()
    except (ImportError, ValueError):
        return
    worker.log_event(START_TOPIC, {"study": job.study, "line": job.line, "start": start_id,
                                   "host": socket.gethostname(), "worker": worker.address,
                                   "pid": os.getpid()})


def _worker_address():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return ""
