"""Identifiability of the links' strength and the particle spacing from records: synthetic
observations at known values, identified from two floe sizes, from one size only and from
one hydrophone only; and where the time goes (YADE, synthesis, features).

    /usr/bin/python3 benchmarks/bench_identify.py              # default: about 20 min on 2 cores
    /usr/bin/python3 benchmarks/bench_identify.py --resume     # keep the runs already made
    /usr/bin/python3 benchmarks/bench_identify.py --sizes 4,12,24 --cod-rates 5e-3,1e-2,2e-2 \
        --seeds 5 --strength 2.5e5:5.5e5:7 --lmin 0.18:0.28:6 --workers 16   # hours

Default: floes of 4 m and 12 m (notch a third of the side, 1.75 m ice), COD
ramps of 5 and 10 mm/s, 1 s of record at 20 kHz on four hydrophones 1.75 m
beyond the middle of each edge, 5 m deep (channel 0 beyond the far edge, the
paper's place); a grid of 4 strengths (0.3-0.5 MPa) x 4 spacings (0.2-0.28 m;
the 4 m floe's jack finds no notch-face particle at 0.3 m for some seeds) x 3
seeds; five truths off the grid points, each observed with its own seed (1001,
1002, ..., none of the grid's). All simulations run once, through the study
runner on a local Dask cluster; every variant below is identified from the
same runs:

- both sizes, four hydrophones;
- each size alone, four hydrophones;
- both sizes, one hydrophone (channel 0).

Printed: per size, how each feature's grid mean moves with log ft and with log
lmin, against its seed-to-seed scatter; per variant, the error of each
identified quantity against the truth (median over the truths, and the
largest), the half-width of its 68 % interval, and how many truths the
interval holds; the same for a cross-validation with more cases (every
interior grid point's runs, one seed at a time, taken as the observation and
identified from the other seeds); then the share of the tasks' time spent in
YADE, in the transfer functions, in synthesis and in the features, and what
reusing a transfer function saves, measured in one run. The misfit surface of
each truth from both sizes goes to OUT/figures/misfit_truth<N>.png.
"""
import argparse
from concurrent.futures import ThreadPoolExecutor
import itertools
import json
import pathlib
import sys
import time
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
from icefrac_acoustics import read_breaks, synthesize
from icefrac_study.features import NAMES, channel_features
from icefrac_study.identify import Simulations, cost_shares, fit_observations
from icefrac_study.misfit import fit, pooled_variance, seed_means
from icefrac_study.misfitplot import misfit_figure
from icefrac_study.observation import Setup, read_observation
from icefrac_study.recording import Recorder
from icefrac_study.simulate import SOURCE, listening, parse_vary, plan_runs, simulate
from icefrac_study.synthetic import TRUTH_FILE, make_observation

QUANTITIES = (("strength_pa", "ft"), ("lmin_m", "lmin"),
              ("micro_fracture_energy_j_m2", "G_f^m"), ("mean_spacing_m", "L̄"))


def numbers(text, kind=float):
    return [kind(v) for v in text.split(",") if v.strip()]


def setup_of(size, cod_rate, duration, fs, ring):
    """A test of a floe of side ``size``: four hydrophones 1.75 m beyond the
    middle of each edge (far edge first), or only the first."""
    m, d = size / 2, 1.75
    hydrophones = ((size + d, m, 5.0), (m, size + d, 5.0), (-d, m, 5.0), (m, -d, 5.0))
    return Setup(size_m=size, notch_m=size / 3, thickness_m=1.75,
                 hydrophones_xyz_m=hydrophones[:ring], cod_rate_m_s=cod_rate,
                 duration_s=duration, fs_hz=fs)


def make_truths(truths, setups, out, workers, resume):
    """Each truth's observation of each setup, made two at a time; returns
    {truth index: {setup name: Observation}}."""
    jobs = []
    for index, (strength, lmin) in enumerate(truths):
        for name, setup in setups.items():
            folder = out / "observations" / f"truth{index + 1}_{name}"
            jobs.append((index, name, folder, setup, strength, lmin, 1001 + index))

    def make(job):
        index, name, folder, setup, strength, lmin, seed = job
        if not (resume and (folder / TRUTH_FILE).is_file()):
            make_observation(folder, setup, strength, lmin, seed)
        return index, name, read_observation(folder), json.loads((folder / TRUTH_FILE).read_text())

    observations, truth_records = {}, {}
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for index, name, observation, truth in pool.map(make, jobs):
            observations.setdefault(index, {})[name] = observation
            truth_records.setdefault(index, {})[name] = truth
    return observations, truth_records


def identified(fitted):
    """{quantity: (best, lo, hi)} of a fit."""
    out = {"strength_pa": (fitted.strength_pa, *fitted.strength_interval),
           "lmin_m": (fitted.lmin_m, *fitted.lmin_interval)}
    out.update(fitted.derived)
    return out


def variant_table(results):
    """Markdown rows: per variant and quantity, the median and largest relative
    error, the median relative half-width of the interval, truths held."""
    lines = ["| variant | quantity | error, median (largest) | interval half-width, median "
             "| truth inside interval |", "|---|---|---|---|---|"]
    for variant, cases in results.items():
        for key, label in QUANTITIES:
            errors = [abs(c["found"][key][0] - c["truth"][key]) / c["truth"][key]
                      for c in cases]
            widths = [0.5 * (c["found"][key][2] - c["found"][key][1]) / c["truth"][key]
                      for c in cases]
            inside = sum(c["found"][key][1] <= c["truth"][key] <= c["found"][key][2]
                         for c in cases)
            lines.append(f"| {variant} | {label} | {100 * np.median(errors):.1f} % "
                         f"({100 * max(errors):.1f} %) | {100 * np.median(widths):.1f} % "
                         f"| {inside} of {len(cases)} |")
    return "\n".join(lines)


def case_table(results):
    lines = ["| variant | truth ft (MPa), lmin (m) | identified ft (MPa) | identified lmin (m) "
             "| χ²_min / terms |", "|---|---|---|---|---|"]
    for variant, cases in results.items():
        for c in cases:
            f = c["found"]
            lines.append(f"| {variant} | {c['truth']['strength_pa'] / 1e6:.3f}, "
                         f"{c['truth']['lmin_m']:.3f} | {f['strength_pa'][0] / 1e6:.3f} "
                         f"[{f['strength_pa'][1] / 1e6:.3f}, {f['strength_pa'][2] / 1e6:.3f}] "
                         f"| {f['lmin_m'][0]:.3f} [{f['lmin_m'][1]:.3f}, {f['lmin_m'][2]:.3f}] "
                         f"| {c['chi2_min']:.1f} / {c['terms']} |")
    return "\n".join(lines)


def cross_validation(simulations, variants):
    """Each interior grid point's runs, one seed at a time, taken as the
    observation and identified from the other seeds: {variant: cases}."""
    grid, derived = simulations.grid, simulations.derived()
    inner = itertools.product(range(1, grid.shape[0] - 1), range(1, grid.shape[1] - 1),
                              range(simulations.seeds))
    inner = list(inner)
    out = {}
    for variant, (chosen, channels) in variants.items():
        samples = {n: simulations.samples(n, channels) for n in chosen}
        cases = []
        for i, j, k in inner:
            observed = {n: s[i, j, k] for n, s in samples.items()}
            if not all(np.isfinite(v).all() for v in observed.values()):
                continue
            others = {n: np.delete(s, k, axis=2) for n, s in samples.items()}
            fitted = fit(grid.strength_pa, grid.lmin_m, others, observed, NAMES, derived)
            truth = {"strength_pa": grid.strength_pa[i], "lmin_m": grid.lmin_m[j],
                     **{key: derived[key][i, j] for key in derived}}
            cases.append({"truth": truth, "found": identified(fitted),
                          "chi2_min": fitted.chi2_min, "terms": fitted.terms})
        out[variant] = cases
    return out


def sensitivity_table(simulations, names):
    """Markdown: per size and feature, the change of its (log) grid mean with log ft
    and with log lmin (least-squares slopes over the grid) and its seed-to-seed
    scatter (log units), and the ratio of each slope to the scatter."""
    grid = simulations.grid
    log_s, log_l = np.meshgrid(np.log(grid.strength_pa), np.log(grid.lmin_m), indexing="ij")
    design = np.column_stack([np.ones(log_s.size), log_s.ravel(), log_l.ravel()])
    lines = ["| size | feature | d/d log ft | d/d log lmin | scatter | ft: slope/scatter "
             "| lmin: slope/scatter |", "|---|---|---|---|---|---|---|"]
    for name in names:
        samples = simulations.samples(name)
        means = seed_means(samples).reshape(-1, len(NAMES))
        ok = np.isfinite(means).all(axis=1)
        slopes = np.linalg.lstsq(design[ok], means[ok], rcond=None)[0]
        scatter = np.sqrt(pooled_variance(samples)[0])
        for k, feature in enumerate(NAMES):
            lines.append(f"| {name} | {feature} | {slopes[1, k]:+.2f} | {slopes[2, k]:+.2f} | "
                         f"{scatter[k]:.2f} | {abs(slopes[1, k]) / scatter[k]:.1f} | "
                         f"{abs(slopes[2, k]) / scatter[k]:.1f} |")
    return "\n".join(lines)


def reuse_ratio(setup, folder):
    """Seconds for one record of the run in ``folder`` by ``synthesize`` (its
    transfer functions made afresh), by a new :class:`Recorder` (made for the
    whole floe) and by that recorder again (reused), measured here in a row."""
    events = read_breaks(folder / "breaks.csv")
    inside = events["t_s"] < setup.samples / setup.fs_hz
    events = {k: v[inside] for k, v in events.items()}
    times = []
    clock = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        synthesize(events, setup.medium(), np.array(setup.hydrophones_xyz_m), fs_hz=setup.fs_hz,
                   duration_s=setup.samples / setup.fs_hz, source=SOURCE, progress=False)
    times.append(time.perf_counter() - clock)
    clock = time.perf_counter()
    recorder = Recorder(listening(setup))
    recorder.record(events, SOURCE)
    times.append(time.perf_counter() - clock)
    clock = time.perf_counter()
    recorder.record(events, SOURCE)
    times.append(time.perf_counter() - clock)
    return times


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="4,12", help="floe sides, m (default 4,12)")
    parser.add_argument("--cod-rates", default="5e-3,1e-2",
                        help="COD rate of each size, m/s (default 5e-3,1e-2)")
    parser.add_argument("--duration", type=float, default=1.0, help="record, s (default 1)")
    parser.add_argument("--fs", type=float, default=20000.0, help="sampling rate, Hz")
    parser.add_argument("--strength", default="3e5:5e5:4", help="grid LO:HI:N, Pa")
    parser.add_argument("--lmin", default="0.20:0.28:4", help="grid LO:HI:N, m")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per grid point")
    parser.add_argument("--truths", default="3.4e5,0.24,4.0e5,0.265,4.6e5,0.215,3.2e5,0.21,4.8e5,0.255",
                        help="strength,lmin pairs of the synthetic observations")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=pathlib.Path, default=ROOT / "out" / "bench_identify")
    parser.add_argument("--resume", action="store_true", help="keep runs already made")
    args = parser.parse_args(argv)

    sizes, rates = numbers(args.sizes), numbers(args.cod_rates)
    if len(rates) != len(sizes):
        raise SystemExit("give one --cod-rates value per size")
    pairs = numbers(args.truths)
    if len(pairs) % 2:
        raise SystemExit("--truths: strength,lmin pairs")
    truths = list(zip(pairs[::2], pairs[1::2]))
    grid = parse_vary([f"strength={args.strength}", f"lmin={args.lmin}"])
    setups = {f"{s:g}m": setup_of(s, r, args.duration, args.fs, 4) for s, r in zip(sizes, rates)}
    start = time.perf_counter()
    observations, truth_records = make_truths(truths, setups, args.out, args.workers,
                                              args.resume)
    truths_s = time.perf_counter() - start
    runs = plan_runs(setups, grid, args.seeds)
    print(f"bench_identify: {len(truths) * len(setups)} synthetic observations made in "
          f"{truths_s:.0f} s; {len(runs)} floe runs to simulate", file=sys.stderr)
    clock = time.perf_counter()
    results, study = simulate(runs, setups, args.out, workers=args.workers,
                              resume=args.resume)
    simulate_s = time.perf_counter() - clock
    simulations = Simulations(grid, args.seeds, runs, results)

    clock = time.perf_counter()
    observed = {i: {name: channel_features(o.record, o.setup) for name, o in obs.items()}
                for i, obs in observations.items()}
    observed_s = time.perf_counter() - clock
    names = list(setups)
    variants = {f"{' + '.join(names)}, 4 hydrophones": (names, None)}
    variants.update({f"{name} only, 4 hydrophones": ([name], None) for name in names})
    variants[f"{' + '.join(names)}, 1 hydrophone"] = (names, [0])
    results_by_variant = {}
    for variant, (chosen, channels) in variants.items():
        cases = []
        for index, (strength, lmin) in enumerate(truths):
            fitted = fit_observations(simulations, {n: observed[index][n] for n in chosen},
                                      {n: channels for n in chosen} if channels else None)
            records = [truth_records[index][n] for n in chosen]
            truth = {"strength_pa": strength, "lmin_m": lmin,
                     "micro_fracture_energy_j_m2":
                         float(np.mean([r["micro_fracture_energy_j_m2"] for r in records])),
                     "mean_spacing_m": float(np.mean([r["mean_spacing_m"] for r in records]))}
            cases.append({"truth": truth, "found": identified(fitted),
                          "chi2_min": fitted.chi2_min, "terms": fitted.terms})
            if not results_by_variant and channels is None:   # the first variant: all data
                misfit_figure(args.out / "figures" / f"misfit_truth{index + 1}.png", fitted,
                              simulations, truth)
        results_by_variant[variant] = cases

    crossed = cross_validation(simulations, variants)
    costs = cost_shares(study, results, observed_s, simulate_s)
    complete = [r for r in study.rows if r.status == "complete"]
    one = next(r for r in complete if r.row.description.startswith(names[-1]))
    reuse = reuse_ratio(setups[names[-1]], one.folder)
    print()
    print(f"Grid: ft {args.strength} Pa × lmin {args.lmin} m × {args.seeds} seeds; sizes "
          f"{', '.join(names)} (COD rates {args.cod_rates} m/s), {args.duration:g} s at "
          f"{args.fs:g} Hz; {len(truths)} truths; {study.count('complete')} of {len(runs)} "
          f"runs complete.\n")
    print(sensitivity_table(simulations, names))
    print()
    print(variant_table(results_by_variant))
    print()
    print(case_table(results_by_variant))
    print("\nCross-validation: every interior grid point's runs, one seed at a time, as the "
          f"observation, identified from the other {args.seeds - 1} seeds:\n")
    print(variant_table(crossed))
    print()
    print("| stage | time summed over the tasks (s) | share |\n|---|---|---|")
    for key, label in (("yade", "YADE (floe runs, start and figures included)"),
                       ("transfer_function", "transfer functions"),
                       ("synthesis", "synthesis"), ("features", "features")):
        print(f"| {label} | {costs[key + '_s']:.1f} | {100 * costs[key + '_share']:.1f} % |")
    print(f"\n{costs['runs']} runs, {costs['transfer_functions_reused']} of them on a reused "
          f"transfer function; simulations {simulate_s:.0f} s of wall time on {args.workers} "
          f"workers, synthetic observations {truths_s:.0f} s.")
    print(f"One record of {one.row.description} ({setups[names[-1]].size_m:g} m, 4 "
          f"hydrophones): synthesize {reuse[0]:.2f} s, a new Recorder {reuse[1]:.2f} s, the "
          f"Recorder reused {reuse[2]:.3f} s ({reuse[0] / reuse[2]:.0f}× less than "
          f"synthesize).")
    (args.out / "bench_identify.json").write_text(json.dumps(
        {"args": {k: str(v) for k, v in vars(args).items()}, "variants": results_by_variant,
         "cross_validation": crossed, "costs": costs, "reuse_s": reuse}, indent=2,
        default=float) + "\n")


if __name__ == "__main__":
    main()
