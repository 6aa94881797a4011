"""Benchmark: a floe run's memory along its record, and what YADE's threads buy.

    /usr/bin/python3 benchmarks/bench_memory.py [--sizes 3 12 30 80] [--duration 12]
                                                [--threads 1 [2]] [--out DIR]

Runs ``yade -n -x yade_scripts/floe<L>m.py --no-acoustics`` (the floe's own
script, with its spacing; ``floe.py --size L`` for a size that has none) for
each size and thread count, one after the other, and reads the child's resident
memory (``/proc/PID/status``, VmRSS) at each of its progress lines, which say
how far the record is.  Prints per run: particles and links, steps per second
of the time loop, the peak memory (the child's largest resident set, from
``wait4``), the memory at 1 s of simulated time and at the end, and the growth
in between (the largest after 1 s over the one at 1 s; the goal is 20 % at
most); then, for more than one thread count, each one's steps per second
against one thread's, measured in the same run.  Each run's samples go to
``DIR/memory_<L>m_j<N>.csv`` (``t_s,rss_mib``).
"""
import argparse
import os
import re
import subprocess
import tempfile
import time

from icefrac_acoustics.floerun import RUN_FILE, read_run_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPTS = os.path.join(ROOT, "yade_scripts")
PROGRESS = re.compile(r"^t =\s*([0-9.]+) s of")


def rss_mib(pid):
    """The process's resident set now, MiB (None once it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def run(size, duration, threads, out, samples_path):
    """One run: (run.json, [(t_s, rss_mib)], peak MiB, wall s); the samples
    also go to ``samples_path`` as they come."""
    own = os.path.join(SCRIPTS, f"floe{size:g}m.py")
    script = ([own] if os.path.isfile(own) else
              [os.path.join(SCRIPTS, "floe.py"), "--size", repr(size)])
    command = ["yade", f"--threads={threads}", "-n", "-x", *script, "--duration", repr(duration),
               "--out", out, "--no-acoustics", "--progress-every", "2"]
    t0 = time.perf_counter()
    child = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    samples = []
    with open(samples_path, "w") as f:
        f.write("t_s,rss_mib\n")
        for line in child.stdout:
            match = PROGRESS.match(line)
            memory = rss_mib(child.pid) if match else None
            if memory is not None:
                samples.append((float(match.group(1)), memory))
                f.write(f"{samples[-1][0]!r},{memory:.1f}\n")
                f.flush()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"bench_memory: {' '.join(command)} failed "
                         f"(exit {os.waitstatus_to_exitcode(status)})")
    info = read_run_json(os.path.join(out, RUN_FILE), complete=True)
    return info, samples, usage.ru_maxrss / 1024.0, wall


def growth(samples, after_s=1.0):
    """(memory at ``after_s``, at the end, largest after ``after_s`` over it − 1)."""
    later = [(t, m) for t, m in samples if t >= after_s]
    if not later:
        return None, None, None
    first = later[0][1]
    return first, later[-1][1], max(m for _, m in later) / first - 1.0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[3.0, 12.0, 30.0, 80.0],
                   metavar="L", help="floe sides, m (default 3 12 30 80)")
    p.add_argument("--duration", type=float, default=12.0, help="record, s (default 12)")
    p.add_argument("--threads", type=int, nargs="+", default=[1], metavar="N",
                   help="YADE threads, each a run (default 1)")
    p.add_argument("--out", default=None, help="folder for the runs (default: a temporary one)")
    args = p.parse_args()
    base = args.out or tempfile.mkdtemp(prefix="bench_memory_")
    os.makedirs(base, exist_ok=True)
    print(f"floe runs of {args.duration:g} s, no acoustics; runs and samples in {base}")
    for size in args.sizes:
        speeds = {}
        for threads in args.threads:
            name = f"{size:g}m_j{threads}"
            record, samples, peak, wall = run(size, args.duration, threads,
                                              os.path.join(base, name),
                                              os.path.join(base, f"memory_{name}.csv"))
            m, r = record["model"], record["results"]
            at_1s, end, grown = growth(samples)
            speeds[threads] = r["steps_per_s"]
            print(f"{size:g} m, -j{threads}: {m['particles']} particles, {m['links']} links, "
                  f"{r['breaks']} breaks; {r['steps']} steps at {r['steps_per_s']:.1f} steps/s "
                  f"({wall:.0f} s wall); peak memory {peak:.0f} MiB"
                  + ("" if at_1s is None else
                     f"; {at_1s:.0f} MiB at 1 s, {end:.0f} MiB at the end, "
                     f"growth after 1 s {100 * grown:.1f} % (goal <= 20 %)"))
        if len(speeds) > 1 and 1 in speeds:
            print(f"{size:g} m: " + ", ".join(
                f"-j{n} {s / speeds[1]:.2f}x the steps/s of -j1" for n, s in speeds.items()
                if n != 1))


if __name__ == "__main__":
    main()
