"""Benchmark: how each damping treats the floe's slowest and fastest modes.

    /usr/bin/python3 benchmarks/bench_damping.py [--config NAME=OPTIONS ...]

For each configuration (floe.py options) the un-notched 30 m floe rings in its
lowest elastic mode and in its highest particle mode (benchmarks/yade_modes.py,
in YADE); printed: each mode's frequency and measured damping ratio, and the
time step.  YADE's local damping λ takes the same share of every mode,
ξ ≈ λ/π; the paper's viscous link stress (``--viscous-time τ``) damps a mode
in proportion to its frequency, ξ = ωτ/2, so it can calm the particles'
ringing and leave the specimen's own vibration, and the crack's jumps, alone.
"""
import argparse
import json
import os
import subprocess
import tempfile

from floe_runs import ROOT, parse_variant

DEFAULT = ["local0.6=--damping 0.6", "local0.2=--damping 0.2",
           "viscous8e-5=--damping 0 --viscous-time 8e-5"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", action="append", type=parse_variant, metavar="NAME=OPTIONS",
                   help="floe.py options (repeatable; default: " + "; ".join(DEFAULT) + ")")
    args = p.parse_args()
    configs = args.config or [parse_variant(c) for c in DEFAULT]
    script = os.path.join(ROOT, "benchmarks", "yade_modes.py")
    print("| damping | time step (ms) | lowest mode (Hz) | its ξ | highest mode (Hz) | its ξ |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, options in configs:
            out = os.path.join(tmp, f"{name}.json")
            subprocess.run(["yade", "-n", "-x", script, out, *options], check=True, cwd=ROOT,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(out) as f:
                r = json.load(f)
            lo, hi = r["lowest"], r["highest"]
            print(f"| {name} | {1e3 * r['dt_s']:.3f} | {lo['frequency_hz']:.1f} | "
                  f"{lo['damping_ratio']:.4f} | {hi['frequency_hz']:.0f} | {hi['damping_ratio']:.3f} |")


if __name__ == "__main__":
    main()
