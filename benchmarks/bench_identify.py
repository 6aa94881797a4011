"""Identification you can trust: how often the intervals hold the truth, with records
heard in noise and radiating at their own crack speeds; why they missed before; and what
the paper's own floe costs.

    /usr/bin/python3 benchmarks/bench_identify.py --out DIR --workers 1            # default case
    /usr/bin/python3 benchmarks/bench_identify.py --case paper --out DIR --workers 1
    /usr/bin/python3 benchmarks/bench_identify.py --out DIR --refine-truth 1 --refine 1

Every floe run is kept in DIR (truths in DIR/observations, the grid in DIR/runs); a run
made before is never made again, so the benchmark resumes where it stopped, and a
second case or a refinement reuses what it can.

Cases (``--case``):

- ``coverage`` (default): floes of 12 m and 36 m (notch a third of the side, 1.75 m ice,
  a COD ramp of 2 mm/s), 6 s of record at 20 kHz on one hydrophone 1.75 m beyond the far
  edge, 5 m deep (a floe run's own); grid ft 0.3-0.6 MPa x lmin 0.55-0.85 m, 4 x 4, three
  seeds; 24 truths off the grid points (the first twelve placed by hand, four of them
  within a tenth of the grid from an edge; the other twelve a quasi-random draw over the
  grid), each observed with a seed of its own (1001-1024): 144 floe runs.
- ``paper``: the 30 m floe at the default spacing (lmin 0.375 m) and a 12 m floe, 3 s of
  record; grid ft 0.3-0.5 MPa x lmin 0.3-0.5 m, 3 x 3, three seeds; five truths, the
  first the default model itself (ft 0.4 MPa, lmin 0.375 m): 64 floe runs.

Every truth's record is made by its floe run at its own crack speed, as a field
record is, and heard noise-free and in flat ambient noise of 70, 80 and 90 dB re
1 uPa^2/Hz (seeded by the truth's seed); the identification measures the level
from the record and hears every simulated record in it. Printed:

- the diagnosis: each feature's pull (observed minus model at the best fit, in
  units of its scatter and the surrogate's error) when every simulated record
  radiates at 430 m/s as before, and when the record's crack speed is identified;
  the truths' own crack speeds; the observed values of one truth against the grid
  means and scatter at the grid point nearest it, at 430 m/s and at the speed heard
  nearest its own;
- per variant (sizes, noise): the error of each quantity against the truth (median,
  largest), the 68 % interval's half-width, and how many truths the 68 % and the 95 %
  intervals hold; the same for leave-one-seed-out cases (every interior grid
  point's runs, one seed at a time, as the observation, identified from the other
  seeds);
- each truth's identification from both sizes in noise-free records;
- the cost: floe runs and core-hours, and where the time went.

With ``--refine-truth I``, truth I (noise-free; its floes ``--refine-sizes``, default
all) is also identified by ``identify --refine N`` (``--refine``) in DIR, its first
round the grid's runs.
"""
import argparse
from concurrent.futures import ProcessPoolExecutor
import itertools
import json
import pathlib
import sys
import time

import numpy as np
from scipy.stats import binomtest

from icefrac_acoustics.floerun import completion
from icefrac_study.features import NAMES, channel_features, combine
from icefrac_study.identify import Simulations, fit_observations, identify
from icefrac_study.misfit import UnsupportedFit, fit
from icefrac_study.misfitplot import misfit_figure
from icefrac_study.observation import Setup, read_observation
from icefrac_study.runner import run_study
from icefrac_study.simulate import (SPEEDS_M_S, Hearing, features_of, floe_name, make_grid,
                                    plan_runs, write_table)
from icefrac_study.synthetic import TRUTH_FILE, make_observation

CASES = {
    "coverage": {"sizes": (12.0, 36.0), "duration": 6.0, "cod_rate": 2e-3,
                 "strength": (3e5, 6e5, 4), "lmin": (0.55, 0.85, 4), "seed0": 1001,
                 "truths": [(4.6e5, 0.70), (3.3e5, 0.58), (5.7e5, 0.82), (3.5e5, 0.80),
                            (5.5e5, 0.60), (3.8e5, 0.68), (5.2e5, 0.77), (4.5e5, 0.57),
                            (3.1e5, 0.72), (5.9e5, 0.67), (4.2e5, 0.84), (4.8e5, 0.63),
                            # 13-24: a scrambled Halton draw over the grid's box (seed 15),
                            # rounded to 10 kPa and 10 mm, kept off its edges
                            (3.2e5, 0.62), (4.7e5, 0.82), (4.0e5, 0.72), (5.5e5, 0.56),
                            (3.6e5, 0.76), (5.1e5, 0.66), (4.4e5, 0.59), (5.9e5, 0.79),
                            (3.1e5, 0.69), (4.5e5, 0.65), (3.8e5, 0.84), (5.3e5, 0.75)]},
    "paper": {"sizes": (30.0, 12.0), "duration": 3.0, "cod_rate": 2e-3,
              "strength": (3e5, 5e5, 3), "lmin": (0.3, 0.5, 3), "seed0": 2001,
              "truths": [(4.0e5, 0.375), (3.5e5, 0.34), (4.6e5, 0.44), (3.3e5, 0.47),
                         (4.8e5, 0.32)]},
}
NOISES = (None, 70.0, 80.0, 90.0)
QUANTITIES = (("strength_pa", "ft"), ("lmin_m", "lmin"),
              ("micro_fracture_energy_j_m2", "G_f^m"), ("mean_spacing_m", "L̄"))
FS_HZ = 20000.0


def setup_of(size, case, ice="fluid"):
    """A test of a floe of side ``size``: one hydrophone where a floe run puts its own."""
    return Setup(size_m=size, notch_m=size / 3, thickness_m=1.75,
                 hydrophones_xyz_m=((size + 1.75, size / 2, 5.0),),
                 cod_rate_m_s=case["cod_rate"], duration_s=case["duration"], fs_hz=FS_HZ,
                 ice=ice)


def noise_name(level):
    return "noise-free" if level is None else f"{level:g} dB"


def noise_level(text):
    """A --noise value: a level in dB re 1 uPa^2/Hz, or none."""
    if text.strip().lower() == "none":
        return None
    value = float(text)
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"--noise {text!r}: a finite level or none")
    return value


def observation_folder(out, truth, name, noise, ice):
    """Where truth ``truth`` (from 0) of floe ``name`` heard in ``noise`` through ``ice`` is."""
    leaf = noise_name(noise).replace(" ", "") + ("" if ice == "fluid" else f"_{ice}")
    return out / "observations" / f"truth{truth + 1}_{name}" / leaf


def run_truth_floes(case, setups, out, workers):
    """The truths' floe runs, on the study runner (kept when made before)."""
    lines = []
    for (i, (strength, lmin)), (name, setup) in itertools.product(enumerate(case["truths"]),
                                                                   setups.items()):
        folder = f"observations/truth{i + 1}_{name}/floe"
        options = setup.floe_options()
        lines.append(" ".join([f"truth{i + 1}_{name}", *map(repr, options.values()),
                               repr(strength), repr(lmin), str(case["seed0"] + i), "False",
                               f"'{folder}'"]))
    columns = ("description", *next(iter(setups.values())).floe_options(), "strength", "lmin",
               "seed", "acoustics", "out")
    table = out / "truths.table"
    table.write_text("\n".join([" ".join(columns), *lines]) + "\n")
    return run_study(table, out, workers=workers, resume=True, report=False, dashboard=False)


def make_truths(case, setups, out, noises=NOISES):
    """{(truth, setup, noise): (Observation, truth.json)} from the truths' floe runs."""
    observations = {}
    for (i, (strength, lmin)), (name, setup), noise in itertools.product(
            enumerate(case["truths"]), setups.items(), noises):
        floe = out / "observations" / f"truth{i + 1}_{name}" / "floe"
        folder = observation_folder(out, i, name, noise, setup.ice)
        if not (folder / TRUTH_FILE).is_file():
            make_observation(folder, setup, strength, lmin, case["seed0"] + i, noise, floe=floe)
        observations[(i, name, noise)] = (read_observation(folder),
                                          json.loads((folder / TRUTH_FILE).read_text()))
    return observations


def _features_job(job):
    folder, hearings, seed = job
    return features_of(folder, hearings, seed)


def grid_features(runs, results, hearings_by_floe, out, workers):
    """Every complete grid run's features for every hearing, made where missing."""
    jobs = [(out / run.folder, hearings_by_floe[run.floe], run.noise_seed()) for run in runs
            if results.get(run.description) is not None]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        made = list(pool.map(_features_job, jobs, chunksize=4))
    done = [run for run in runs if results.get(run.description) is not None]
    return {run.description: record for run, record in zip(done, made)}


def truth_record(truths, names):
    """The truth of a case from its observations' truth.json (averaged over sizes)."""
    records = [truths[n] for n in names]
    return {"strength_pa": records[0]["strength_pa"], "lmin_m": records[0]["lmin_m"],
            "micro_fracture_energy_j_m2": float(np.mean(
                [r["micro_fracture_energy_j_m2"] for r in records])),
            "mean_spacing_m": float(np.mean([r["mean_spacing_m"] for r in records]))}


def identified(fitted):
    """{quantity: (best, lo, hi, lo95, hi95)} of a fit."""
    out = {key: (fitted.best[name], *fitted.interval68[name], *fitted.interval95[name])
           for key, name in (("strength_pa", "strength"), ("lmin_m", "lmin"))}
    out.update(fitted.derived)
    return out


def variant_table(results):
    """Markdown: per variant and quantity, the median and largest relative error, the
    median relative half-width of the 68 % interval, and the truths each interval holds."""
    lines = ["| variant | quantity | error, median (largest) | 68 % half-width, median "
             "| 68 % holds the truth | 95 % holds the truth |", "|---|---|---|---|---|---|"]
    for variant, cases in results.items():
        cases = [c for c in cases if c.get("found")]
        if not cases:
            continue
        for key, label in QUANTITIES:
            errors = [abs(c["found"][key][0] - c["truth"][key]) / c["truth"][key] for c in cases]
            widths = [0.5 * (c["found"][key][2] - c["found"][key][1]) / c["truth"][key]
                      for c in cases]
            in68 = sum(c["found"][key][1] <= c["truth"][key] <= c["found"][key][2] for c in cases)
            in95 = sum(c["found"][key][3] <= c["truth"][key] <= c["found"][key][4] for c in cases)
            lines.append(f"| {variant} | {label} | {100 * np.median(errors):.1f} % "
                         f"({100 * max(errors):.1f} %) | {100 * np.median(widths):.1f} % "
                         f"| {in68} of {len(cases)} | {in95} of {len(cases)} |")
    return "\n".join(lines)


def goal_table(by_variant, crossed, names, noises=NOISES):
    """Markdown: per noise level, the truths and the leave-one-seed-out cases
    together, how often each interval holds the truth, against the goals
    (68 %: 55-80 % of the cases; 95 %: at least 85 %)."""
    lines = ["| records | quantity | cases | 68 % holds the truth [95 % range of the rate] "
             "| 95 % holds the truth [95 % range of the rate] |", "|---|---|---|---|---|"]
    for noise in noises:
        key = f"{' + '.join(names)}, {noise_name(noise)}"
        cases = [c for c in by_variant[key] + crossed[key] if c.get("found")]
        for quantity, label in QUANTITIES[:2]:
            in68 = sum(c["found"][quantity][1] <= c["truth"][quantity] <= c["found"][quantity][2]
                       for c in cases)
            in95 = sum(c["found"][quantity][3] <= c["truth"][quantity] <= c["found"][quantity][4]
                       for c in cases)
            n = len(cases)
            if not n:
                continue
            lines.append(f"| {noise_name(noise)} | {label} | {n} | {in68} ({100 * in68 / n:.1f} %"
                         f"{'' if 0.55 <= in68 / n <= 0.80 else ', off the goal'}) "
                         f"{rate_range(in68, n)} | {in95} ({100 * in95 / n:.1f} %"
                         f"{'' if in95 / n >= 0.85 else ', off the goal'}) "
                         f"{rate_range(in95, n)} |")
    return "\n".join(lines)


def rate_range(hits, n):
    """The rate that ``hits`` of ``n`` cases measure, as its 95 % Clopper-Pearson range
    in percent: how far a count of this many cases can be from the rate it measures."""
    ci = binomtest(hits, n).proportion_ci(0.95)
    return f"[{100 * ci.low:.0f}, {100 * ci.high:.0f} %]"


def case_table(cases):
    lines = ["| truth ft (MPa), lmin (m) | crack speeds (m/s): own, identified | identified ft "
             "(MPa) [68 %] | identified lmin (m) [68 %] | χ²_min / terms |",
             "|---|---|---|---|---|"]
    for c in cases:
        f = c["found"]
        speeds = "; ".join(f"{own:.0f}, {found[0]:.0f} [{found[1]:.0f}, {found[2]:.0f}]"
                           for own, found in zip(c["own_speeds"], c["speeds"]))
        lines.append(f"| {c['truth']['strength_pa'] / 1e6:.3f}, {c['truth']['lmin_m']:.3f} | "
                     f"{speeds} | {f['strength_pa'][0] / 1e6:.3f} "
                     f"[{f['strength_pa'][1] / 1e6:.3f}, {f['strength_pa'][2] / 1e6:.3f}] | "
                     f"{f['lmin_m'][0]:.3f} [{f['lmin_m'][1]:.3f}, {f['lmin_m'][2]:.3f}] | "
                     f"{c['chi2_min']:.1f} / {c['terms']} |")
    return "\n".join(lines)


def pulls_table(by_assumption, names):
    """Markdown: per size and feature, the median |pull| and the mean pull over the
    truths, for each assumption about the crack speed."""
    heads = list(by_assumption)
    lines = ["| size | feature | " + " | ".join(f"{h}: median abs pull, mean pull"
                                                 for h in heads) + " |",
             "|---|---|" + "---|" * len(heads)]
    for name in names:
        for feature in NAMES:
            cells = []
            for head in heads:
                pulls = [c["pulls"][name][feature]["pull"] for c in by_assumption[head]
                         if c.get("pulls") and feature in c["pulls"][name]]
                cells.append(f"{np.median(np.abs(pulls)):.2f}, {np.mean(pulls):+.2f}"
                             if pulls else "–")
            lines.append(f"| {name} | {feature} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def nearest_point_table(simulations, hearings430, observed, truth, names, speed_index):
    """Markdown: one truth's observed features against the mean and scatter of the runs
    at the grid point nearest it, heard at 430 m/s and at the speed heard nearest the
    record's own (log units)."""
    points = simulations.points
    scaled = (points - [truth["strength_pa"], truth["lmin_m"]]) / np.ptp(points, axis=0)
    p = int(np.argmin(np.sum(scaled ** 2, axis=1)))
    lines = [f"Grid point ({points[p, 0] / 1e6:.2f} MPa, {points[p, 1]:.2f} m), log units:\n",
             "| size | feature | observed | 430 m/s: mean ± scatter | own speed: mean ± "
             "scatter |", "|---|---|---|---|---|"]
    for name in names:
        fixed = hearings430.samples(name)[p, :, 0]
        own = simulations.samples(name)[p, :, speed_index[name]]
        y = observed[name]
        for k, feature in enumerate(NAMES):
            lines.append(f"| {name} | {feature} | {y[k]:+.2f} | {np.mean(fixed[:, k]):+.2f} ± "
                         f"{np.std(fixed[:, k], ddof=1):.2f} | {np.mean(own[:, k]):+.2f} ± "
                         f"{np.std(own[:, k], ddof=1):.2f} |")
    return "\n".join(lines)


def sensitivity_table(simulations, names, speed_m_s):
    """Markdown: per size and feature, the change of the grid means (log) with log ft and
    log lmin (least squares over the grid), and the seeds' scatter, heard at the crack
    speed nearest ``speed_m_s``: which feature pins which parameter."""
    points = simulations.points
    design = np.column_stack([np.ones(len(points)), np.log(points[:, 0]), np.log(points[:, 1])])
    s = int(np.argmin(np.abs(np.log(np.asarray(SPEEDS_M_S) / speed_m_s))))
    lines = [f"At {SPEEDS_M_S[s]:.0f} m/s:\n",
             "| size | feature | d/d log ft | d/d log lmin | scatter | ft: slope/scatter "
             "| lmin: slope/scatter |", "|---|---|---|---|---|---|---|"]
    for name in names:
        samples = simulations.samples(name)[:, :, s]             # (points, seeds, features)
        means = np.nanmean(samples, axis=1)
        deviations = samples - means[:, None]
        dof = np.sum(np.isfinite(samples[..., 0]).sum(axis=1) - 1)
        scatter = np.sqrt(np.nansum(deviations ** 2, axis=(0, 1)) / dof)
        ok = np.isfinite(means).all(axis=1)
        slopes = np.linalg.lstsq(design[ok], means[ok], rcond=None)[0]
        for k, feature in enumerate(NAMES):
            lines.append(f"| {name} | {feature} | {slopes[1, k]:+.2f} | {slopes[2, k]:+.2f} | "
                         f"{scatter[k]:.2f} | {abs(slopes[1, k]) / scatter[k]:.1f} | "
                         f"{abs(slopes[2, k]) / scatter[k]:.1f} |")
    return "\n".join(lines)


def with_silent_runs(simulations, observed, grid, names, derived):
    """The fit as it was before runs that did not crack within the record were left out."""
    samples = {n: simulations.samples(n, silent=True) for n in names}
    values = {n: np.array([combine(observed[n])[f] for f in NAMES]) for n in names}
    try:
        return fit(simulations.points, [grid], samples, values, NAMES, SPEEDS_M_S,
                   derived=derived)
    except UnsupportedFit:
        return None


def fit_case(simulations, observed, grids, names, covariance="full"):
    """Fit ``observed`` ({name: channel features}); None when the runs do not support it."""
    try:
        return fit_observations(simulations, {n: observed[n] for n in names}, grids,
                                covariance=covariance)
    except UnsupportedFit as error:
        print(f"  unsupported: {error}", file=sys.stderr)
        return None


def record_case(fitted, truth, own_speeds, names):
    if fitted is None:
        return {"truth": truth}
    return {"truth": truth, "found": identified(fitted), "chi2_min": fitted.chi2_min,
            "terms": fitted.terms, "pulls": fitted.pulls, "own_speeds": own_speeds,
            "speeds": [fitted.crack_speed[n] or (np.nan,) * 5 for n in names]}


def leave_one_seed_out(simulations, grid, names, derived):
    """Each interior grid point's runs, one seed at a time, as the observation heard at
    the speed nearest its floe's own, identified from the other seeds (none with two
    seeds: one seed left has no scatter to weigh the features by)."""
    if simulations.seeds < 3:
        return []
    points = simulations.points.tolist()
    cases = []
    inner = itertools.product(grid.strength_pa[1:-1], grid.lmin_m[1:-1],
                              range(1, simulations.seeds + 1))
    samples = {n: simulations.samples(n) for n in names}
    own = {}
    for run in simulations.runs:
        records = simulations.results.get(run.description)
        if records:
            own[(run.floe, run.point, run.seed)] = next(iter(records.values()))[
                "floe_crack_speed_m_s"]
    speeds = np.asarray(SPEEDS_M_S)
    for strength, lmin, seed in inner:
        p = points.index([strength, lmin])
        observed, truth_speeds = {}, []
        for n in names:
            speed = own[(simulations.floes[n], (strength, lmin), seed)]
            s = int(np.argmin(np.abs(np.log(speeds / speed))))
            observed[n] = samples[n][p, seed - 1, s]
            truth_speeds.append(speeds[s])
        others = {n: np.delete(samples[n], seed - 1, axis=1) for n in names}
        try:
            fitted = fit(simulations.points, [grid], others, observed, NAMES, SPEEDS_M_S,
                         derived=derived)
        except UnsupportedFit:
            continue
        truth = {"strength_pa": strength, "lmin_m": lmin,
                 **{key: derived[key][p] for key in derived}}
        cases.append(record_case(fitted, truth, truth_speeds, names))
    return cases


def cost_table(study, truths_study, observations_s, fits_s, noise_levels):
    """Floe runs and core-hours: each run's own time from its model to its last
    file (run.json's run_s, one core each; YADE's start not counted), the
    truths' included, and the records' synthesis and features."""
    by_size = {}
    for row in study.rows + truths_study.rows:
        info, _ = completion(row.folder)
        if info is not None:
            by_size.setdefault(info["floe_size_m"], []).append(info["stages_s"]["run_s"])
    lines = ["| floe | runs | median run time (s) | core-hours |", "|---|---|---|---|"]
    for size, walls in sorted(by_size.items()):
        lines.append(f"| {size:g} m | {len(walls)} | {np.median(walls):.0f} | "
                     f"{sum(walls) / 3600:.2f} |")
    total = [w for walls in by_size.values() for w in walls]
    lines.append(f"| all | {len(total)} | | {sum(total) / 3600:.2f} |")
    lines.append(f"\nRecords and features of every run (10 crack speeds, {noise_levels} noise "
                 f"level(s), "
                 f"made here): {observations_s / 3600:.2f} core-hours; the fits "
                 f"{fits_s / 60:.1f} min.")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", choices=sorted(CASES), default="coverage")
    parser.add_argument("--out", type=pathlib.Path, required=True,
                        help="folder of the runs (kept; the benchmark resumes from it)")
    parser.add_argument("--workers", type=int, default=1,
                        help="floe runs at a time (default 1: the machine is shared)")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--refine-truth", type=int, metavar="I",
                        help="also identify truth I with identify --refine")
    parser.add_argument("--refine", type=int, default=1, metavar="N")
    parser.add_argument("--refine-sizes", metavar="NAMES",
                        help="the floes of the refined truth, e.g. 12m (default: all)")
    parser.add_argument("--ice", choices=("fluid", "elastic"), default="fluid",
                        help="the ice every record is heard through (default fluid, the "
                             "paper's)")
    parser.add_argument("--noise", action="append", type=noise_level, metavar="DB",
                        help="a noise level (dB re 1 uPa^2/Hz, or none), repeatable "
                             "(default: none, 70, 80, 90; none is always included)")
    parser.add_argument("--truths", type=int, metavar="N", help="the first N truths only")
    args = parser.parse_args(argv)
    case = {**CASES[args.case], "truths": CASES[args.case]["truths"][:args.truths]}
    noises = tuple(dict.fromkeys([None] + args.noise)) if args.noise else NOISES
    suffix = "" if args.ice == "fluid" else f"_{args.ice}"
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    setups = {f"{s:g}m": setup_of(s, case, args.ice) for s in case["sizes"]}
    names = list(setups)
    grid = make_grid(np.linspace(*case["strength"][:2], case["strength"][2]),
                     np.linspace(*case["lmin"][:2], case["lmin"][2]))
    runs = plan_runs(setups, grid.points, args.seeds)
    print(f"bench_identify {args.case}: {len(runs)} grid runs and "
          f"{len(case['truths']) * len(setups)} truths' runs", file=sys.stderr)
    clock = time.perf_counter()
    truths_study = run_truth_floes(case, setups, out, args.workers)
    write_table(out / "identify.table", runs, setups)
    study = run_study(out / "identify.table", out, workers=args.workers, resume=True,
                      report=False, dashboard=False)
    floes_s = time.perf_counter() - clock

    clock = time.perf_counter()
    observations = make_truths(case, setups, out, noises)
    measured = {noise: {n: observations[(0, n, noise)][0].noise_db for n in names}
                for noise in noises}
    hearings = {(n, noise): Hearing(setups[n], measured_level)
                for noise in noises for n, measured_level in measured[noise].items()}
    # every truth's noise is measured from its record; the grid hears each at the first
    # truth's measured level (they agree within a fraction of a dB, printed below)
    fixed = {n: Hearing(setups[n], None, (430.0,)) for n in names}
    by_floe = {floe_name(setups[n]): [hearings[(n, noise)] for noise in noises] + [fixed[n]]
               for n in names}
    complete = {r.row.description: (r.status == "complete") or None for r in study.rows}
    results = grid_features(runs, complete, by_floe, out, args.workers)
    observed = {key: channel_features(o.record, o.setup) for key, (o, _) in observations.items()}
    observations_s = time.perf_counter() - clock

    clock = time.perf_counter()
    floes = {n: floe_name(setups[n]) for n in names}
    sims = {noise: Simulations(runs, results, args.seeds,
                               {n: hearings[(n, noise)] for n in names}, floes)
            for noise in noises}
    sims430 = Simulations(runs, results, args.seeds, fixed, floes)
    derived = sims[None].derived()
    variants = {f"{' + '.join(names)}, {noise_name(noise)}": (names, noise) for noise in noises}
    variants.update({f"{n} only, noise-free": ([n], None) for n in names})
    by_variant, lines = {}, []
    for variant, (chosen, noise) in variants.items():
        cases = []
        for i in range(len(case["truths"])):
            obs = {n: observed[(i, n, noise)] for n in chosen}
            fitted = fit_case(sims[noise], obs, [grid], chosen)
            truths = {n: observations[(i, n, noise)][1] for n in chosen}
            cases.append(record_case(fitted, truth_record(truths, chosen),
                                     [truths[n]["crack_speed_m_s"] for n in chosen], chosen))
            if fitted is not None and variant.endswith("noise-free") and len(chosen) > 1:
                misfit_figure(out / "figures" / f"misfit_truth{i + 1}{suffix}.png", fitted, sims[noise],
                              [grid], truths[chosen[0]])
        by_variant[variant] = cases
        print(f"  {variant}: {sum('found' in c for c in cases)} fits", file=sys.stderr)
    cases430 = []
    for i in range(len(case["truths"])):
        obs = {n: observed[(i, n, None)] for n in names}
        fitted = fit_case(sims430, obs, [grid], names)
        truths = {n: observations[(i, n, None)][1] for n in names}
        cases430.append(record_case(fitted, truth_record(truths, names),
                                    [truths[n]["crack_speed_m_s"] for n in names], names))
    both = f"{' + '.join(names)}, noise-free"
    assumed = {"every record at 430 m/s": cases430, "crack speed identified": by_variant[both]}
    diagonal = []
    for i in range(len(case["truths"])):
        obs = {n: observed[(i, n, None)] for n in names}
        fitted = fit_case(sims[None], obs, [grid], names, covariance="diagonal")
        truths = {n: observations[(i, n, None)][1] for n in names}
        diagonal.append(record_case(fitted, truth_record(truths, names),
                                    [truths[n]["crack_speed_m_s"] for n in names], names))
    kept = []
    for i in range(len(case["truths"])):
        obs = {n: observed[(i, n, None)] for n in names}
        truths = {n: observations[(i, n, None)][1] for n in names}
        kept.append(record_case(with_silent_runs(sims[None], obs, grid, names, derived),
                                truth_record(truths, names),
                                [truths[n]["crack_speed_m_s"] for n in names], names))
    crossed = {f"{' + '.join(names)}, {noise_name(noise)}":
               leave_one_seed_out(sims[noise], grid, names, derived)
               for noise in noises}
    fits_s = time.perf_counter() - clock

    speeds = np.asarray(SPEEDS_M_S)
    own = {n: observations[(0, n, None)][1]["crack_speed_m_s"] for n in names}
    speed_index = {n: int(np.argmin(np.abs(np.log(speeds / own[n])))) for n in names}
    y = {n: np.array([combine(observed[(0, n, None)])[f] for f in NAMES]) for n in names}

    lines.append(f"Case {args.case}: grid ft {case['strength'][0] / 1e6:g}-"
                 f"{case['strength'][1] / 1e6:g} MPa × lmin {case['lmin'][0]:g}-"
                 f"{case['lmin'][1]:g} m, {case['strength'][2]} × {case['lmin'][2]} × "
                 f"{args.seeds} seeds; floes {', '.join(names)}, {case['duration']:g} s at "
                 f"{FS_HZ:g} Hz, one hydrophone; {len(case['truths'])} truths; "
                 f"{study.count('complete')} of {len(runs)} grid runs complete.")
    lines.append("\nNoise levels measured from the truths' records (dB re 1 µPa²/Hz): "
                 + "; ".join(f"{noise_name(noise)}: " + ", ".join(
                     f"{n} {np.min(v):.1f}-{np.max(v):.1f}" if v else f"{n} none"
                     for n, v in ((n, [observations[(i, n, noise)][0].noise_db
                                       for i in range(len(case["truths"]))
                                       if observations[(i, n, noise)][0].noise_db is not None])
                                  for n in names)) for noise in noises))
    lines.append("\nThe truths' own crack speeds (m/s): " + "; ".join(
        f"{n}: " + ", ".join(f"{observations[(i, n, None)][1]['crack_speed_m_s']:.0f}"
                             for i in range(len(case["truths"]))) for n in names))
    lines.append("\nPulls over the truths, noise-free, both sizes:\n")
    lines.append(pulls_table(assumed, names))
    lines.append(f"\nTruth 1 ({case['truths'][0][0] / 1e6:g} MPa, {case['truths'][0][1]:g} m; "
                 "own crack speeds " + ", ".join(f"{own[n]:.0f}" for n in names)
                 + " m/s; heard nearest at " + ", ".join(f"{speeds[speed_index[n]]:.0f}"
                                                         for n in names) + " m/s):\n")
    lines.append(nearest_point_table(sims[None], sims430, y, case_truth(case), names,
                                     speed_index))
    lines.append("\nWhich feature pins which parameter, noise-free, " + args.ice + " ice:\n")
    lines.append(sensitivity_table(sims[None], names, 536.0))
    lines.append(f"\nRuns that did not crack within the record (left out): "
                 f"{', '.join(sims[None].silent()) or 'none'}")
    lines.append("\nAs before (every record at 430 m/s) against the crack speed identified, "
                 "a diagonal covariance, and the runs that did not crack kept in:\n")
    lines.append(variant_table({**assumed,
                                "crack speed identified, diagonal covariance": diagonal,
                                "crack speed identified, runs that did not crack kept": kept}))
    lines.append("\nTruths off the grid points:\n")
    lines.append(variant_table(by_variant))
    lines.append("\nLeave one seed out (interior grid points):\n")
    lines.append(variant_table(crossed))
    lines.append("\nThe goals, truths and leave-one-seed-out cases together:\n")
    lines.append(goal_table(by_variant, crossed, names, noises))
    lines.append("\nEach truth, both sizes, noise-free:\n")
    lines.append(case_table(by_variant[both]))
    lines.append("\nCost:\n")
    lines.append(cost_table(study, truths_study, observations_s, fits_s, len(noises)))
    lines.append(f"\n(floe runs waited for here: {floes_s / 60:.1f} min of wall time)")

    if args.refine_truth:
        i = args.refine_truth - 1
        chosen = args.refine_sizes.split(",") if args.refine_sizes else names
        folders = [observations[(i, n, None)][0].folder for n in chosen]
        strength, lmin = case["truths"][i]
        # in the benchmark's own folder: the grid's runs are the first round's
        identify(folders, out, grid, args.seeds, refine=args.refine, workers=args.workers,
                 resume=True, truth={"strength_pa": strength, "lmin_m": lmin})
        record = json.loads((out / "identified.json").read_text())
        lines.append(f"\nTruth {i + 1} from {' + '.join(chosen)}, refined "
                     f"(--refine {args.refine}):\n")
        lines.append("| round | grid | new runs | ft (MPa) [68 %] [95 %] | lmin (m) [68 %] "
                     "[95 %] | refine because |\n|---|---|---|---|---|---|")
        for r in record["rounds"]:
            g = r["grid"]
            lines.append(f"| {r['round']} | {len(g['strength_pa'])} × {len(g['lmin_m'])}, "
                         f"ft {g['strength_pa'][0] / 1e6:g}-{g['strength_pa'][-1] / 1e6:g}, "
                         f"lmin {g['lmin_m'][0]:g}-{g['lmin_m'][-1]:g} | {r['runs_new']} | "
                         f"{r['strength_pa'] / 1e6:.3f} [{r['strength_pa_lo'] / 1e6:.3f}, "
                         f"{r['strength_pa_hi'] / 1e6:.3f}] [{r['strength_pa_lo95'] / 1e6:.3f}, "
                         f"{r['strength_pa_hi95'] / 1e6:.3f}] | {r['lmin_m']:.3f} "
                         f"[{r['lmin_m_lo']:.3f}, {r['lmin_m_hi']:.3f}] [{r['lmin_m_lo95']:.3f}, "
                         f"{r['lmin_m_hi95']:.3f}] | {r['refine_because'] or '–'} |")
        lines.append(f"\nSettled in round {record['settled_round']}; at the edge: "
                     f"{record['at_edge'] or 'none'}.")
    print("\n".join(lines))
    (out / f"bench_identify{suffix}.json").write_text(json.dumps(
        {"case": args.case, "ice": args.ice, "variants": by_variant, "assumed_430": cases430,
         "silent_runs_kept": kept,
         "diagonal": diagonal, "leave_one_seed_out": crossed}, indent=2,
        default=lambda v: None if v is None else float(v)) + "\n")


def case_truth(case):
    strength, lmin = case["truths"][0]
    return {"strength_pa": strength, "lmin_m": lmin}


if __name__ == "__main__":
    main()
