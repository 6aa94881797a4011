"""Observed records → the links' strength and the particle spacing, and from them the
micro-fracture energy G_f^m and the mean spacing L̄ (the paper's closing question).

"Make various choices of these values and simulate for each choice the
acoustic signals, then identify the choice for which the match is optimum":
every grid point × seed × observed floe is a floe run with the test's
geometry and loading (:mod:`.simulate`, on the study runner); each record,
observed or simulated, is reduced to the same features (:mod:`.features`),
the simulated ones heard in the observation's own noise and at a range of
crack speeds; the posterior of the parameters follows from the seeds'
scatter and the surrogate's error between the points (:mod:`.misfit`), and
``--refine`` runs rounds of finer grids centred on the best fit
(:mod:`.refine`).

Definitions (as the model makes them, from each run's ``run.json``):

- G_f^m, ``micro_fracture_energy_j_m2``: the energy one link dissipates by
  breaking, per unit of its cross-section, ½ ft εb l (the area under the
  paper's triangular law, Fig. 2, times the link length), averaged over the
  links; with the crack-band rule εb = 1.35 ft/(E L̄), so G_f^m ≈ ½ (ft²/E)
  · 1.35 · (1 + cov²) · l/L̄;
- L̄, ``mean_spacing_m``: the paper's mean particle spacing (lmin + lmax)/2,
  the one the crack-band rule scales with; ``mean_link_length_m`` (the mean
  length of the links the packing made) is given beside it.
"""
from dataclasses import dataclass
import csv
import json
import math
import pathlib
import re
import sys
import time

import numpy as np

from .features import FEATURES, NAMES, channel_features, combine, untransform
from .misfit import FINE_SPEEDS_PER_STEP, fit
from .observation import read_observation
from .refine import at_edge, next_grid, reasons, settled_round
from .simulate import (KEYS, PARAMETERS, UNITS, Hearing, check_points, floe_name, plan_runs,
                       simulate)

IDENTIFIED_FILE = "identified.json"
MISFIT_FILE = "misfit.csv"
#: run.json quantities given at the best fit, with their intervals.
DERIVED = ("micro_fracture_energy_j_m2", "mean_spacing_m", "mean_link_length_m")


@dataclass
class Simulations:
    """The runs of an identification and what came of them: ``results``
    {description: {hearing key: features record}, None for a run that
    failed}; ``hearings`` {observation: its :class:`~.simulate.Hearing`};
    ``floes`` {observation: its floe's name}."""

    runs: list
    results: dict
    seeds: int
    hearings: dict
    floes: dict

    @property
    def points(self):
        """(P, 2) every (strength, lmin) run, sorted."""
        return np.array(sorted({run.point for run in self.runs}))

    def samples(self, observation, channels=None, silent=False):
        """(points, seeds, speeds, features) transformed features of an
        observation's runs over ``channels`` (None: all); NaN for a run that
        failed and, unless ``silent``, for a run whose record holds no crack
        jump (:meth:`silent`)."""
        hearing = self.hearings[observation]
        index = {tuple(p): i for i, p in enumerate(self.points.tolist())}
        out = np.full((len(index), self.seeds, len(hearing.speeds_m_s), len(NAMES)), np.nan)
        for run in self.runs:
            record = (self.results.get(run.description) or {}).get(hearing.key())
            if run.floe != self.floes[observation] or record is None:
                continue
            if not silent and record["jumps"] == 0:
                continue
            for s, per_speed in enumerate(record["channels"]):
                combined = combine(per_speed, channels)
                out[index[run.point], run.seed - 1, s] = [combined[n] for n in NAMES]
        return out

    def derived(self):
        """{quantity: (P,)} means over all runs at each point of the
        :data:`DERIVED` quantities of the runs' ``run.json``."""
        index = {tuple(p): i for i, p in enumerate(self.points.tolist())}
        sums = {key: np.zeros(len(index)) for key in DERIVED}
        counts = np.zeros(len(index))
        for run in self.runs:
            records = self.results.get(run.description)
            if records:
                record = next(iter(records.values()))
                counts[index[run.point]] += 1
                for key in DERIVED:
                    sums[key][index[run.point]] += record["model"][key]
        with np.errstate(invalid="ignore", divide="ignore"):
            return {key: value / counts for key, value in sums.items()}

    def silent(self):
        """The runs whose floe did not crack within the record (no crack jump
        in it): their features are the floors a silent record makes, or the
        noise's, not a measurement of the ice, and they are left out of the
        means and the scatter. The observed floes did crack, so the fit is
        that of floes which crack within the record."""
        return sorted(run.description for run in self.runs
                      if any(record["jumps"] == 0
                             for record in (self.results.get(run.description) or {}).values()))

    def missing(self):
        """The points at which some observation has no complete run."""
        out = set()
        for observation in self.hearings:
            complete = np.isfinite(self.samples(observation, silent=True)).all(
                axis=(2, 3)).any(axis=1)
            out |= {tuple(p) for p, ok in zip(self.points.tolist(), complete) if not ok}
        return sorted(out)


def fit_observations(simulations, observed, grids, channels=None, covariance="full"):
    """:func:`icefrac_study.misfit.fit` of ``observed`` ({observation: its
    record's channel features}) against the simulations, on the ``grids`` run,
    over ``channels`` ({observation: channel indices}; None: all)."""
    channels = channels or {}
    samples = {name: simulations.samples(name, channels.get(name)) for name in observed}
    values = {name: np.array([combine(per_channel, channels.get(name))[n] for n in NAMES])
              for name, per_channel in observed.items()}
    speeds = next(iter(simulations.hearings.values())).speeds_m_s
    return fit(simulations.points, grids, samples, values, NAMES, speeds,
               derived=simulations.derived(), covariance=covariance,
               missing=simulations.missing())


def read_observations(folders, noise_db=None):
    """The observations in ``folders``, each named after its folder (made
    unique and fit for a file name); ``noise_db`` (dB re 1 µPa²/Hz) replaces
    every observation's own noise level when given."""
    if noise_db is not None and not math.isfinite(noise_db):
        raise ValueError(f"--noise-level must be a finite number (dB re 1 µPa²/Hz), got "
                         f"{noise_db!r}")
    observations, names = [], set()
    for folder in folders:
        observation = read_observation(folder)
        base = re.sub(r"[^A-Za-z0-9.-]+", "_", observation.name).strip("._") or "observation"
        name, n = base, 2
        while name in names:
            name, n = f"{base}_{n}", n + 1
        names.add(name)
        observation.name = name
        if noise_db is not None:
            observation.noise_db, observation.noise_source = float(noise_db), "--noise-level"
        observations.append(observation)
    return observations


def parse_truth(text):
    """``strength=4e5,lmin=0.3`` → {"strength_pa": 4e5, "lmin_m": 0.3}."""
    values = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        key = KEYS.get(name.strip())
        try:
            number = float(value)
        except ValueError:
            number = None
        if key is None or number is None or not number > 0:
            raise ValueError(f"--truth {text!r}: expected strength=PA,lmin=M (positive "
                             "numbers)")
        values[key] = number
    if len(values) != 2:
        raise ValueError(f"--truth {text!r}: give both strength and lmin")
    return values


def check_refine(grid, refine):
    """Refuse ``--refine`` for a grid with a parameter of a single value."""
    if refine < 0:
        raise ValueError(f"--refine must be 0 or more, got {refine}")
    if refine:
        fixed = [name for name in PARAMETERS if name not in grid.varied]
        if fixed:
            name = fixed[0]
            raise ValueError(f"--refine refines every parameter, but {name} has the single "
                             f"value {grid.axes[name][0]:.6g} {UNITS[name]}: give "
                             f"--vary {name}=LO:HI:N with N >= 2")


def identify(folders, out, grid, seeds=3, *, refine=0, noise_db=None, scheduler=None,
             workers=None, truth=None, resume=False, overwrite=False, retries=1, stream=None):
    """The whole identification; writes ``identified.json``, ``misfit.csv``
    and ``figures/misfit.png`` in ``out`` and returns (its :class:`~.misfit.Fit`,
    the paths written)."""
    stream = sys.stderr if stream is None else stream
    start = time.perf_counter()
    if seeds < 2:
        raise ValueError(f"seeds must be at least 2 (the misfit weighs each feature by the "
                         f"seeds' scatter), got {seeds}")
    check_refine(grid, refine)
    observations = read_observations(folders, noise_db)
    if not observations:
        raise ValueError("no observation given")
    setups = {o.name: o.setup for o in observations}
    check_points(grid.points, setups)
    out = pathlib.Path(out)
    hearings = {o.name: Hearing(o.setup, o.noise_db) for o in observations}
    floes = {o.name: floe_name(o.setup) for o in observations}
    by_floe = {}
    for name, hearing in hearings.items():
        by_floe.setdefault(floes[name], {})[hearing.key()] = hearing
    by_floe = {floe: list(h.values()) for floe, h in by_floe.items()}
    tests = ", ".join(f"{o.name}: {o.setup.size_m:g} m, {len(o.setup.hydrophones_xyz_m)} "
                      f"hydrophone(s), noise {_noise_text(o)}" for o in observations)
    print(f"identify: {len(observations)} observed test(s) ({tests})", file=stream)
    clock = time.perf_counter()
    observed = {o.name: channel_features(o.record, o.setup) for o in observations}
    for o in observations:
        if not np.any(observed[o.name]["jumps"] > 0):
            raise ValueError(f"{o.folder}: no crack jump is picked in the record, on any "
                             "channel; there is nothing to identify from")
    observed_s = time.perf_counter() - clock

    grids, fits, rounds, runs = [grid], [], [], {}
    while True:
        round_number = len(grids) - 1
        new = [r for r in plan_runs(setups, grids[-1].points, seeds) if r.description not in runs]
        runs.update({r.description: r for r in new})
        print(f"identify: round {round_number}: {_grid_text(grids[-1])} × {seeds} seeds; "
              f"{len(new)} floe runs new, {len(runs) - len(new)} from earlier rounds",
              file=stream)
        results, study = simulate(list(runs.values()), setups, by_floe, out,
                                  scheduler=scheduler, workers=workers, retries=retries,
                                  resume=resume or round_number > 0,
                                  overwrite=overwrite and round_number == 0, stream=stream)
        simulations = Simulations(list(runs.values()), results, seeds, hearings, floes)
        fitted = fit_observations(simulations, observed, grids)
        fits.append(fitted)
        wanted = reasons(grids[-1], fitted)
        rounds.append({"round": round_number, "grid": grids[-1].as_dict(),
                       "runs_new": len(new), "runs_total": len(runs),
                       **_answer(fitted), "refine_because": wanted})
        print(summary(fitted, prefix=f"  round {round_number}: "), file=stream)
        if not (round_number < refine or (wanted and round_number < 2 * refine)):
            break
        following = next_grid(grids, fitted)
        check_points(following.points, setups)
        if all(r.description in runs for r in plan_runs(setups, following.points, seeds)):
            print("identify: the next round's grid holds no new point; stopping", file=stream)
            break
        grids.append(following)

    edge = at_edge(grids[-1], fitted)
    missing = simulations.missing()
    warnings = _warnings(fitted, grids[-1], edge, simulations.silent(), missing)
    settled = None if edge else settled_round(fits)
    costs = cost_shares(study, results, observed_s, time.perf_counter() - start)
    paths = [write_identified(out / IDENTIFIED_FILE, fitted, observations, observed,
                              simulations, study, truth, costs, rounds, settled, edge,
                              warnings, missing),
             write_misfit_csv(out / MISFIT_FILE, fitted, simulations, observed)]
    from .misfitplot import misfit_figure
    paths.append(misfit_figure(out / "figures" / "misfit.png", fitted, simulations, grids,
                               truth))
    print(summary(fitted, truth), file=stream)
    for warning in warnings:
        print(f"identify: warning: {warning}", file=stream)
    for path in paths:
        print(f"  wrote {path}", file=stream)
    return fitted, paths


def _warnings(fitted, final_grid, edge, silent, missing):
    """What the answer should be read with: a best fit on or beyond the final
    grid's ``edge``, runs that did not crack (``silent``), grid points with no
    complete run (``missing``)."""
    # The fit spans every round's runs, so its best can lie beyond the last,
    # narrower grid as well as on its edge.
    warnings = [f"the best fit of {name} ({fitted.best[name]:.6g} {UNITS[name]}) lies on or "
                f"beyond the edge of the final grid ({final_grid.axes[name][0]:.6g}-"
                f"{final_grid.axes[name][-1]:.6g} {UNITS[name]}): the truth may lie beyond; "
                "widen --vary or add --refine" for name in edge]
    if silent:
        warnings.append(f"{len(silent)} run(s) did not crack within the record, left out "
                        "of the means and the scatter: " + ", ".join(silent))
    if missing:
        warnings.append(f"{len(missing)} grid point(s) have no complete run, the fit does "
                        "without them: " + ", ".join(f"(strength {s:.6g} Pa, lmin {m:.6g} m)"
                                                     for s, m in missing))
    return warnings


def _noise_text(observation):
    if observation.noise_db is None:
        return f"none ({observation.noise_source})"
    return f"{observation.noise_db:.1f} dB re 1 µPa²/Hz ({observation.noise_source})"


def _grid_text(grid):
    parts = []
    for name, values in grid.axes.items():
        if values.size == 1:
            parts.append(f"{name} {values[0]:.6g} {UNITS[name]} (fixed)")
        else:
            parts.append(f"{values.size} {name} {values[0]:.6g}-{values[-1]:.6g} {UNITS[name]}")
    return " × ".join(parts)


def _answer(fitted):
    """The best fit and intervals of the parameters, as identified.json keys."""
    out = {}
    for name in PARAMETERS:
        key = KEYS[name]
        out.update(_with_interval(key, fitted.best[name], fitted.interval68[name],
                                  fitted.interval95[name]))
    return out


def _with_interval(name, best, interval, interval95):
    return {name: best, f"{name}_lo": interval[0], f"{name}_hi": interval[1],
            f"{name}_lo95": interval95[0], f"{name}_hi95": interval95[1]}


def cost_shares(study, results, observed_s, wall_s):
    """Where the time went: YADE (the floe runs, their start and figures
    included), the records' transfer functions and synthesis, and the
    features, summed over the complete runs (s, and shares of their sum).
    A run kept from before (``--resume``, an earlier round) counts with the
    times it took then."""
    parts = dict.fromkeys(("yade_s", "transfer_function_s", "synthesis_s", "features_s"), 0.0)
    reused = tasks = 0
    for row in study.rows:
        records = results.get(row.row.description)
        if row.status != "complete" or not records:
            continue
        timings = {k: sum(r["timings_s"][k] for r in records.values())
                   for k in ("transfer_function", "synthesis", "features")}
        made = sum(timings.values())
        if row.result is not None:
            wall, after = row.result.wall_s, row.result.after_s
        else:
            wall, after = float(row.kept.get("wall_time_s") or made), made
        parts["yade_s"] += max(wall - after, 0.0)
        for key, value in timings.items():
            parts[f"{key}_s"] += value
        reused += any(r["transfer_function_reused"] for r in records.values())
        tasks += 1
    parts["features_s"] += observed_s
    total = sum(parts.values())
    shares = {k.replace("_s", "_share"): (v / total if total else 0.0) for k, v in parts.items()}
    return {**parts, **shares, "runs": tasks, "transfer_functions_reused": reused,
            "wall_s": wall_s}


def write_identified(path, fitted, observations, observed, simulations, study, truth, costs,
                     rounds, settled, edge, warnings, missing):
    """``identified.json``: the best fit and intervals, how it was reached."""
    record = _answer(fitted)
    for key in DERIVED:
        best, lo, hi, lo95, hi95 = fitted.derived[key]
        record.update(_with_interval(key, best, (lo, hi), (lo95, hi95)))
    failed = [r for r in study.rows if r.status != "complete"]
    record.update({
        "definitions": {
            "micro_fracture_energy_j_m2": "G_f^m: energy one link dissipates by breaking, per "
                                          "unit of its cross-section, 1/2 ft eps_b l, mean "
                                          "over the links (run.json model)",
            "mean_spacing_m": "L: the paper's mean particle spacing (lmin + lmax)/2, lmax = "
                              "2 lmin",
            "mean_link_length_m": "mean length of the packing's links",
            "interval": "_lo/_hi: 16th-84th percentiles (68 %), _lo95/_hi95: 2.5th-97.5th "
                        "percentiles (95 %) of the posterior's marginal, which counts the "
                        "seeds' scatter, the surrogate's error between the points and each "
                        "record's unknown crack speed (icefrac_study.misfit)",
            "pull": "(observed - model) / sqrt(scatter^2 + surrogate^2) at the best fit, "
                    "transformed features (log)"},
        "identified": fitted.varied,
        "chi2_min": fitted.chi2_min, "terms": fitted.terms, "degrees_of_freedom": fitted.dof,
        "covariance_scaled_by": fitted.scale,
        "rounds": rounds, "settled_round": settled, "at_edge": edge, "warnings": warnings,
        "missing_points": [{"strength_pa": s, "lmin_m": m} for s, m in missing],
        "features_left_out": fitted.left_out,
        "truth": truth,
        "seeds": simulations.seeds,
        "observations": [_observation_record(o, observed[o.name], fitted, simulations)
                         for o in observations],
        "runs": {"planned": len(study.rows), "complete": study.count("complete"),
                 "failed": [{"description": r.row.description, "status": r.status,
                             "message": r.summary()} for r in failed],
                 "ledger": str(study.ledger)},
        "cost": costs,
    })
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2) + "\n")
    return path


def _observation_record(observation, observed, fitted, simulations):
    speed = fitted.crack_speed[observation.name]
    record = {"name": observation.name, "folder": str(observation.folder),
              "source": observation.source, "setup": observation.setup.as_dict(),
              "noise_level_db": observation.noise_db, "noise_source": observation.noise_source,
              "features": {n: float(untransform(n, v)) for n, v in combine(observed).items()},
              "pulls": fitted.pulls[observation.name],
              "shared_packing_correlation": dict(zip(
                  [n for n in NAMES if n not in fitted.left_out[observation.name]],
                  fitted.shared_packing_correlation[observation.name].tolist()))}
    if speed is not None:
        record.update({"crack_speed_m_s": speed[0], "crack_speed_m_s_lo": speed[1],
                       "crack_speed_m_s_hi": speed[2], "crack_speed_m_s_lo95": speed[3],
                       "crack_speed_m_s_hi95": speed[4],
                       "crack_speeds_heard_m_s": list(
                           simulations.hearings[observation.name].speeds_m_s)})
    return record


def write_misfit_csv(path, fitted, simulations, observed):
    """``misfit.csv``: every observation × point × seed, its features (in
    their units, channels combined) heard at the crack speed of those made
    nearest the observation's identified one, and misfits at that speed:
    ``misfit`` of the run against its observation, Σ (y − s)²/(2σ²) over the
    features used, and ``point_misfit``, Σ (y − m)²/(σ² (1 + 1/K)) of its
    point's mean of K seeds."""
    columns = ["observation", "strength_pa", "lmin_m", "seed", "status", "crack_speed_m_s",
               *[f.name for f in FEATURES], "misfit", "point_misfit", "folder"]
    points = simulations.points.tolist()
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        for name, per_channel in observed.items():
            hearing = simulations.hearings[name]
            speeds = np.asarray(hearing.speeds_m_s)
            speed = fitted.crack_speed[name]
            s = int(np.argmin(np.abs(np.log(speeds / speed[0])))) if speed else 0
            samples = simulations.samples(name)[:, :, s]
            used = [k for k, n in enumerate(NAMES) if n not in fitted.left_out[name]]
            y = np.array([combine(per_channel)[n] for n in NAMES])
            variance = np.full(len(NAMES), np.nan)
            variance[used] = _nearest_variance(fitted.variance[name], speeds, speed)
            counts = np.isfinite(samples).all(axis=2).sum(axis=1)
            with np.errstate(invalid="ignore"):
                means = np.nanmean(samples, axis=1)
            for run in simulations.runs:
                if run.floe != simulations.floes[name]:
                    continue
                p = points.index(list(run.point))
                row = [name, f"{run.strength_pa:.9g}", f"{run.lmin_m:.9g}", run.seed]
                values = samples[p, run.seed - 1]
                if not np.isfinite(values).all():
                    writer.writerow(row + ["failed", ""] + [""] * (len(NAMES) + 2)
                                    + [run.folder])
                    continue
                misfit = np.sum((y[used] - values[used]) ** 2 / (2.0 * variance[used]))
                point = np.sum((y[used] - means[p, used]) ** 2
                               / (variance[used] * (1.0 + 1.0 / counts[p])))
                writer.writerow(row + ["complete", f"{speeds[s]:.6g}"]
                                + [f"{float(untransform(n, v)):.6g}" for n, v in
                                   zip(NAMES, values)]
                                + [f"{misfit:.6g}", f"{point:.6g}", run.folder])
    return pathlib.Path(path)


def _nearest_variance(variance, speeds, speed):
    """The seeds' variances (features,) at the speed heard nearest ``speed``:
    ``variance`` (fine speeds, features) is the fit's, at
    :func:`.misfit.fine_speeds` of the speeds heard."""
    if speed is None:
        return variance[0]
    nearest = int(np.argmin(np.abs(np.log(speeds / speed[0]))))
    return variance[nearest * FINE_SPEEDS_PER_STEP]


def summary(fitted, truth=None, prefix="identified: "):
    """The result in a few lines for the terminal."""
    s, m = fitted.best["strength"], fitted.best["lmin"]
    (slo, shi), (mlo, mhi) = fitted.interval68["strength"], fitted.interval68["lmin"]
    (slo95, shi95), (mlo95, mhi95) = fitted.interval95["strength"], fitted.interval95["lmin"]
    lines = [f"{prefix}ft = {s / 1e6:.3f} MPa [{slo / 1e6:.3f}, {shi / 1e6:.3f}] "
             f"(95 %: [{slo95 / 1e6:.3f}, {shi95 / 1e6:.3f}]), lmin = {m:.3f} m "
             f"[{mlo:.3f}, {mhi:.3f}] (95 %: [{mlo95:.3f}, {mhi95:.3f}])"]
    if fitted.derived:
        g, sp = fitted.derived["micro_fracture_energy_j_m2"], fitted.derived["mean_spacing_m"]
        lines.append(f"  G_f^m = {g[0]:.2f} J/m² [{g[1]:.2f}, {g[2]:.2f}], L̄ = {sp[0]:.3f} m "
                     f"[{sp[1]:.3f}, {sp[2]:.3f}]; chi2_min {fitted.chi2_min:.1f} over "
                     f"{fitted.terms} terms")
    speeds = [f"{name} {v[0]:.0f} m/s [{v[1]:.0f}, {v[2]:.0f}]"
              for name, v in fitted.crack_speed.items() if v is not None]
    if speeds:
        lines.append("  crack speeds: " + ", ".join(speeds))
    if truth:
        lines.append(f"  truth: ft = {truth['strength_pa'] / 1e6:.3f} MPa, "
                     f"lmin = {truth['lmin_m']:.3f} m")
    return "\n".join(lines)
