"""One table through ``icefrac_study run`` on Dask and through ``yade-batch``, timed
in one run; prints both wall times, their ratio, and whether the rows agree.

    /usr/bin/python3 benchmarks/bench_study.py                  # 12 short rows (~5 s each)
    /usr/bin/python3 benchmarks/bench_study.py --table yade_scripts/sizes.table
    /usr/bin/python3 benchmarks/bench_study.py --loopback       # also: dask scheduler + workers

Both engines run two rows at a time (``--workers``): yade-batch with
``--job-threads=1 -j N --nice 0``, the study on a LocalCluster of N single-threaded
workers (with ``--loopback`` also on a separately started ``dask scheduler``
and ``dask worker --nthreads 1 --nworkers N`` on this machine, as on many
machines). The study runs without its report, which yade-batch does not make.
Every row's breaks.csv must be byte-identical between the engines. Wall
times on a shared machine move with its load (printed with each run); CPU
times much less.
"""
import argparse
import json
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
from icefrac_study.table import output_folders, read_table

FLOE = ROOT / "yade_scripts" / "floe.py"
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def short_table(path, rows):
    """``rows`` 12 m floes of 4 s record, one seed each: a few seconds per row."""
    lines = ["# bench_study: short rows", "description size duration seed out"]
    lines += [f"floe12m_s{seed} 12 4.0 {seed} 'runs/s{seed}'" for seed in range(1, rows + 1)]
    path.write_text("\n".join(lines) + "\n")
    return path


def timed(command, cwd, log):
    """(wall time, CPU time of the command and all it waited for), s."""
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with open(log, "w") as f:
        p = subprocess.run(command, cwd=cwd, env=ENV, stdout=f, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, command))} failed ({p.returncode}); see {log}")
    return wall, (after.ru_utime + after.ru_stime) - (cpu.ru_utime + cpu.ru_stime)


def batch_command(table_path, workers):
    def command(root):
        # nice 0 (yade-batch's default is 10) as the study's YADE, so that other
        # load on the machine takes as much from both
        return ["yade-batch", "--job-threads=1", "-j", str(workers), "--nice", "0",
                "--disable-pynotify", str(table_path), str(FLOE)]
    return command


def study_command(table_path, *cluster):
    def command(root):
        return [sys.executable, "-m", "icefrac_study", "run", str(table_path), "--out-root",
                str(root), "--no-report", *cluster]
    return command


def loopback_cluster(workers, folder):
    """A ``dask scheduler`` and ``dask worker`` on this machine; (address, processes)."""
    scheduler_file = folder / "scheduler.json"
    scheduler = subprocess.Popen(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--scheduler-file", str(scheduler_file)], env=ENV, cwd=folder,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    while not scheduler_file.exists():
        time.sleep(0.1)
    address = json.loads(scheduler_file.read_text())["address"]
    worker = subprocess.Popen(["dask", "worker", address, "--nthreads", "1", "--nworkers",
                               str(workers)], env=ENV, cwd=folder,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return address, (worker, scheduler)


def compare(table, roots):
    """Rows whose breaks.csv differs between the run roots (or is missing)."""
    differing = []
    for line, folder in output_folders(table, ".").items():
        contents = {(root / folder / "breaks.csv").read_bytes()
                    if (root / folder / "breaks.csv").exists() else None for root in roots}
        if len(contents) != 1 or None in contents:
            differing.append(str(folder))
    return differing


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--table", type=pathlib.Path,
                        help="a yade-batch table to run instead of the short rows")
    parser.add_argument("--rows", type=int, default=12, help="short rows (default 12)")
    parser.add_argument("--workers", type=int, default=2, help="rows at a time (default 2)")
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs of each engine, in rotating order (default 1)")
    parser.add_argument("--loopback", action="store_true",
                        help="also time the study on a separately started scheduler")
    args = parser.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="bench_study-"))
    table_path = (args.table.resolve() if args.table
                  else short_table(work / "short.table", args.rows))
    table = read_table(table_path)
    print(f"table {table_path}: {len(table.rows)} rows, {args.workers} at a time; in {work}; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")

    engines = {"yade-batch": batch_command(table_path, args.workers),
               "icefrac_study, LocalCluster": study_command(table_path, "--workers",
                                                            str(args.workers))}
    processes = ()
    if args.loopback:
        address, processes = loopback_cluster(args.workers, work)
        engines["icefrac_study, dask scheduler + worker"] = study_command(
            table_path, "--scheduler", address)
    walls = {name: [] for name in engines}
    cpus = {name: [] for name in engines}
    roots = []
    try:
        for repeat in range(args.repeat):
            names = list(engines)
            names = names[repeat % len(names):] + names[:repeat % len(names)]  # rotate order
            for name in names:
                root = work / f"run{repeat}-{len(roots)}"
                root.mkdir()
                command = engines[name](root)
                wall, cpu = timed(command, root, root.with_suffix(".log"))
                walls[name].append(wall)
                cpus[name].append(cpu)
                roots.append(root)
                print(f"  {name}: {wall:.1f} s, CPU {cpu:.1f} s (load average "
                      f"{os.getloadavg()[0]:.2f})", flush=True)
    finally:
        for process in processes:
            process.terminate()
            process.wait()

    base = sum(walls["yade-batch"]) / args.repeat
    base_cpu = sum(cpus["yade-batch"]) / args.repeat
    print(f"{'':40s} {'wall (s)':>9s} {'ratio':>6s} {'CPU (s)':>9s} {'ratio':>6s}")
    for name, times in walls.items():
        wall, cpu = sum(times) / len(times), sum(cpus[name]) / len(times)
        print(f"{name:40s} {wall:9.1f} {wall / base:6.3f} {cpu:9.1f} {cpu / base_cpu:6.3f}")
    print("(means over the repeats; CPU: the command and every process it waited for, so "
          "without the loopback's separately started workers)")
    differing = compare(table, roots)
    print("breaks.csv byte-identical across engines for every row" if not differing
          else f"breaks.csv DIFFERS for {', '.join(differing)}")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
