"""Benchmark: does the crack run along the ligament?  N seeds x variants of the 30 m floe.

    /usr/bin/python3 benchmarks/bench_crack_path.py [--seeds 10] [--jobs 2]
        [--duration 12] [--variant NAME=OPTIONS ...] [--out DIR]

Each variant is a set of floe.py options (``--variant "damping0.6=--damping 0.6"``;
``defaults=`` for none); every variant runs with seeds 1..N, without acoustics.
Prints, per variant, the median and the worst seed and then every seed of the
run.json ``crack_path`` measures of the whole record: the fraction of breaks
within 3 m (L/10) of the symmetry line, the furthest x reached within that band,
the breaks' RMS distance from the line and the median crack speed; then the
peak load, the number of breaks and the wall time.  Runs already complete in
``--out`` are read, not redone.
"""
import argparse
import os
import statistics
import tempfile

from floe_runs import parse_variant, run_many

COLUMNS = (("fraction_in_band", "in band", "{:.2f}", min),
           ("reach_x_m", "reach x (m)", "{:.1f}", min),
           ("spread_m", "spread (m)", "{:.2f}", max),
           ("speed_m_s", "speed (m/s)", "{:.0f}", max))


def path_value(rec, key, window="whole_record"):
    value = rec["crack_path"][window][key]
    return float("nan") if value is None else value


def table(results, seeds):
    lines = ["| variant | measure | median | worst | " + " | ".join(f"seed {s}" for s in seeds) + " |",
             "|---|---|---|---|" + "---|" * len(seeds)]
    for name, runs in results.items():
        rows = [(label, fmt, worst, [path_value(runs[s], key) for s in seeds])
                for key, label, fmt, worst in COLUMNS]
        rows.append(("peak load (MN)", "{:.2f}", min,
                     [runs[s]["results"]["peak_load_n"] / 1e6 for s in seeds]))
        rows.append(("breaks", "{:.0f}", min, [runs[s]["results"]["breaks"] for s in seeds]))
        rows.append(("wall (s)", "{:.0f}", max, [runs[s]["wall_s"] for s in seeds]))
        for label, fmt, worst, values in rows:
            finite = [v for v in values if v == v]
            med = fmt.format(statistics.median(finite)) if finite else "–"
            bad = fmt.format(worst(finite)) if finite else "–"
            cells = " | ".join(fmt.format(v) if v == v else "–" for v in values)
            lines.append(f"| {name} | {label} | {med} | {bad} | {cells} |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=10, help="seeds 1..N (default 10)")
    p.add_argument("--jobs", type=int, default=os.cpu_count(), help="YADE runs at a time")
    p.add_argument("--duration", type=float, default=12.0, help="record length, s")
    p.add_argument("--size", type=float, default=30.0, help="floe side, m")
    p.add_argument("--variant", action="append", type=parse_variant, metavar="NAME=OPTIONS",
                   help="floe.py options of one variant (repeatable; default: defaults=)")
    p.add_argument("--out", default=None, help="folder for the runs (default: a temporary one)")
    args = p.parse_args()
    variants = args.variant or [("defaults", [])]
    seeds = list(range(1, args.seeds + 1))
    root = args.out or tempfile.mkdtemp(prefix="bench_crack_path_")
    common = ["--size", str(args.size), "--duration", str(args.duration), "--no-acoustics"]
    results = run_many(variants, seeds, root, args.jobs, common)
    print(f"{args.size:g} m floe, {args.duration:g} s of record, seeds 1-{args.seeds}; "
          f"crack path over the whole record (band = L/10 about y = L/2)")
    print(table(results, seeds))
    print(f"runs in {root}")


if __name__ == "__main__":
    main()
