"""Benchmark: the particle spacing as a lever, at the paper's micro values and at fixed fracture energy.

    /usr/bin/python3 benchmarks/bench_spacing.py [--seeds 5] [--jobs 2] [--out DIR]
        [--spacings 0.75,0.53,0.375] [--damping LAMBDA]

The 30 m floe (12 s) at each minimum spacing Lmin (Lmax = 2 Lmin, particles
at the paper's density scaled by (0.75 m / Lmin)²), once with the links'
εb/εp held at the paper's 1.2 ("strain": the energy per unit crack area
falls with the spacing) and once with the crack-band rule (that energy held
at the paper's).  Per variant, the median over seeds (and the worst seed) of:
the crack path (fraction of breaks within 3 m of y = 15 m, reach along it),
the peak load, the crack speed, breaks per metre of crack advance, the
hydrophone record's RMS statistics (its largest 12 ms RMS and the time the
RMS stays above a tenth of that), the energy dissipated by the links per
metre of crack, and the wall time of a run.  The record is synthesised here
from each run's breaks.csv (icefrac_acoustics, the run's own crack speed).
Runs already complete in ``--out`` are read, not redone (the folders are
bench_crack_path.py's).
"""
import argparse
import os
import statistics
import tempfile

import numpy as np

from floe_runs import run_many

from icefrac_acoustics import rms_history, source_for_run, synthesize
from icefrac_acoustics.medium import medium_for_run


def record_stats(folder, run):
    """Largest 12 ms RMS (Pa) and how long the RMS stays above a tenth of it (s)."""
    source, _ = source_for_run(run)
    rec = synthesize(os.path.join(folder, "breaks.csv"), medium_for_run(run),
                     run["hydrophone_xyz_m"], fs_hz=20000.0, duration_s=12.0, source=source,
                     progress=False)
    _, rms = rms_history(rec.p_pa, rec.fs_hz, 0.012)
    return float(rms.max()), float(np.sum(rms > 0.1 * rms.max()) * 0.012)


def measures(folder, run):
    c = run["crack_path"]["whole_record"]
    advance = max((c["reach_x_m"] or run["notch_m"]) - run["notch_m"], 0.0)
    rms_max, active = record_stats(folder, run)
    e = run["energy"]
    return {"in band": c["fraction_in_band"], "reach x (m)": c["reach_x_m"] or float("nan"),
            "peak load (MN)": run["results"]["peak_load_n"] / 1e6,
            "speed (m/s)": c["speed_m_s"] or float("nan"),
            "breaks per m": run["results"]["breaks"] / advance if advance else float("nan"),
            "RMS max (Pa)": rms_max, "RMS > 10 % (s)": active,
            "link energy per m (kJ/m)": e["dissipated_by_links_j"] / advance / 1e3
            if advance else float("nan"),
            "wall (s)": run["wall_s"]}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="seeds 1..N (default 5)")
    p.add_argument("--jobs", type=int, default=os.cpu_count(), help="YADE runs at a time")
    p.add_argument("--spacings", default="0.75,0.53,0.375", help="Lmin values, m")
    p.add_argument("--out", default=None, help="folder for the runs (default: a temporary one)")
    p.add_argument("--damping", type=float, default=None,
                   help="YADE local damping of every run (default: the model's)")
    args = p.parse_args()
    variants = []
    for s in (float(v) for v in args.spacings.split(",")):
        geometry = ["--lmin", str(s), "--lmax", str(2 * s)]
        variants.append((f"s{s:g}cb", geometry))
        variants.append((f"s{s:g}st", geometry + ["--softening", "strain"]))
    seeds = list(range(1, args.seeds + 1))
    root = args.out or tempfile.mkdtemp(prefix="bench_spacing_")
    common = ["--size", "30.0", "--duration", "12.0", "--no-acoustics"]
    if args.damping is not None:
        common += ["--damping", str(args.damping)]
    runs = run_many(variants, seeds, root, args.jobs, common)
    table = {name: [measures(os.path.join(root, name, f"seed{s}"), runs[name][s]) for s in seeds]
             for name, _ in variants}
    keys = list(next(iter(table.values()))[0])
    digits = {"in band": 2, "reach x (m)": 1, "peak load (MN)": 2, "breaks per m": 1,
              "RMS > 10 % (s)": 2, "link energy per m (kJ/m)": 3}
    print("30 m floe, 12 s, seeds 1-%d: median (min-max) over seeds" % args.seeds)
    print("| variant | " + " | ".join(keys) + " |")
    print("|---|" + "---|" * len(keys))
    for name, rows in table.items():
        cells = []
        for k in keys:
            v = [r[k] for r in rows if r[k] == r[k]]
            d = digits.get(k, 0)
            cells.append(f"{statistics.median(v):.{d}f} ({min(v):.{d}f}–{max(v):.{d}f})"
                         if v else "–")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"runs in {root}")


if __name__ == "__main__":
    main()
