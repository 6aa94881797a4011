"""Many floe runs for the benchmarks: variants x seeds, a few YADE processes at a time.

Each run is ``yade -n -x yade_scripts/floe.py OPTIONS --seed S --out DIR`` in a
child process; its ``run.json`` is what comes back.  A run whose folder
already holds a complete ``run.json`` with the same parameters is read, not
redone, so an interrupted benchmark resumes where it stopped.
"""
from concurrent.futures import ThreadPoolExecutor, as_completed
import json
import os
import shlex
import subprocess
import sys
import time

from icefrac_acoustics.floerun import RUN_FILE, read_run_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, "yade_scripts", "floe.py")


def parse_variant(text):
    """``NAME=OPTIONS`` (``defaults=`` for none) → (name, [options])."""
    name, sep, options = text.partition("=")
    if not sep or not name:
        raise ValueError(f"variant {text!r}: expected NAME=OPTIONS")
    return name, shlex.split(options)


def run_one(out, options, seed, timeout=None):
    """One floe run in ``out``; returns its run.json (dict, with the benchmark's
    ``argv`` and ``wall_s`` added) or raises with YADE's output."""
    argv = options + ["--seed", str(seed)]
    record, mark = os.path.join(out, RUN_FILE), os.path.join(out, "bench.json")
    if os.path.exists(record) and os.path.exists(mark):
        with open(mark) as g:
            bench = json.load(g)
        done = read_run_json(record)
        if done.get("status") == "complete" and bench.get("argv") == argv:
            return dict(done, **bench)
    t0 = time.perf_counter()
    p = subprocess.run(["yade", "-n", "-x", SCRIPT, *argv, "--out", out,
                        "--progress-every", "1e9"], cwd=ROOT, capture_output=True, text=True,
                       timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"{out}: yade exited {p.returncode}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    bench = {"argv": argv, "wall_s": time.perf_counter() - t0}
    with open(mark, "w") as g:
        json.dump(bench, g)
    return dict(read_run_json(record, complete=True), **bench)


def run_many(variants, seeds, root, jobs, common=()):
    """Run every variant x seed; return {name: {seed: run.json}} and print progress."""
    tasks = [(name, options, seed) for name, options in variants for seed in seeds]
    results = {name: {} for name, _ in variants}
    t0 = time.perf_counter()

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_one, os.path.join(root, name, f"seed{seed}"),
                               list(common) + options, seed): (name, seed)
                   for name, options, seed in tasks}
        for k, future in enumerate(as_completed(futures), 1):
            name, seed = futures[future]
            results[name][seed] = future.result()
            elapsed = time.perf_counter() - t0
            print(f"  [{k}/{len(tasks)}] {name} seed {seed} done; {elapsed:.0f} s elapsed, "
                  f"about {elapsed * (len(tasks) - k) / k:.0f} s left", file=sys.stderr, flush=True)
    return results
