"""Observed records → the links' strength and the particle spacing, and from them the
micro-fracture energy G_f^m and the mean spacing L̄ (the paper's closing question).

"Make various choices of these values and simulate for each choice the
acoustic signals, then identify the choice for which the match is optimum":
every grid point × seed × observed test is a floe run with the test's
geometry and loading (:mod:`.simulate`, on the study runner); each record,
observed or simulated, is reduced to the same features (:mod:`.features`);
the misfit weighs each by its seed-to-seed scatter and is minimised between
grid points (:mod:`.misfit`).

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
import pathlib
import re
import sys
import time

import numpy as np

from .features import FEATURES, NAMES, channel_features, combine, untransform
from .misfit import fit
from .observation import read_observation
from .simulate import plan_runs, simulate

IDENTIFIED_FILE = "identified.json"
MISFIT_FILE = "misfit.csv"
#: run.json quantities given at the best fit, with their intervals.
DERIVED = ("micro_fracture_energy_j_m2", "mean_spacing_m", "mean_link_length_m")


@dataclass
class Simulations:
    """The runs of an identification and what came of them: ``results``
    {description: features.json's record, None for a run that failed}."""

    grid: object
    seeds: int
    runs: list
    results: dict

    def samples(self, setup_name, channels=None):
        """(strength, lmin, seed, feature) transformed features of a setup's
        runs over ``channels`` (None: all); NaN for a run that failed."""
        out = np.full(self.grid.shape + (self.seeds, len(NAMES)), np.nan)
        for index, run in self._indexed(setup_name):
            record = self.results.get(run.description)
            if record is not None:
                combined = combine(record["channels"], channels)
                out[index] = [combined[name] for name in NAMES]
        return out

    def derived(self):
        """{quantity: (strength, lmin)} means over all runs at each grid point
        of the :data:`DERIVED` quantities of the runs' ``run.json``."""
        sums = {key: np.zeros(self.grid.shape) for key in DERIVED}
        counts = np.zeros(self.grid.shape)
        for index, run in self._indexed(None):
            record = self.results.get(run.description)
            if record is not None:
                counts[index[:2]] += 1
                for key in DERIVED:
                    sums[key][index[:2]] += record["model"][key]
        with np.errstate(invalid="ignore", divide="ignore"):
            return {key: value / counts for key, value in sums.items()}

    def _indexed(self, setup_name):
        strengths, lmins = list(self.grid.strength_pa), list(self.grid.lmin_m)
        for run in self.runs:
            if setup_name is None or run.setup_name == setup_name:
                yield ((strengths.index(run.strength_pa), lmins.index(run.lmin_m),
                        run.seed - 1), run)


def fit_observations(simulations, observed, channels=None):
    """:func:`icefrac_study.misfit.fit` of ``observed`` ({setup name: its
    record's channel features}) against the simulations, over ``channels``
    ({setup name: channel indices}; None: all)."""
    channels = channels or {}
    samples = {name: simulations.samples(name, channels.get(name)) for name in observed}
    values = {name: np.array([combine(per_channel, channels.get(name))[n] for n in NAMES])
              for name, per_channel in observed.items()}
    return fit(simulations.grid.strength_pa, simulations.grid.lmin_m, samples, values, NAMES,
               derived=simulations.derived())


def read_observations(folders):
    """The observations in ``folders``, each named after its folder (made
    unique and fit for a file name)."""
    observations, names = [], set()
    for folder in folders:
        observation = read_observation(folder)
        base = re.sub(r"[^A-Za-z0-9.-]+", "_", observation.name).strip("._") or "observation"
        name, n = base, 2
        while name in names:
            name, n = f"{base}_{n}", n + 1
        names.add(name)
        observation.name = name
        observations.append(observation)
    return observations


def parse_truth(text):
    """``strength=4e5,lmin=0.3`` → {"strength_pa": 4e5, "lmin_m": 0.3}."""
    values = {}
    for part in text.split(","):
        name, _, value = part.partition("=")
        key = {"strength": "strength_pa", "lmin": "lmin_m"}.get(name.strip())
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


def identify(folders, out, grid, seeds=3, *, scheduler=None, workers=None, truth=None,
             resume=False, overwrite=False, retries=1, stream=None):
    """The whole identification; writes ``identified.json``, ``misfit.csv``
    and ``figures/misfit.png`` in ``out`` and returns (its :class:`~.misfit.Fit`,
    the paths written)."""
    stream = sys.stderr if stream is None else stream
    start = time.perf_counter()
    if seeds < 2:
        raise ValueError(f"seeds must be at least 2 (the misfit weighs each feature by the "
                         f"seeds' scatter), got {seeds}")
    observations = read_observations(folders)
    if not observations:
        raise ValueError("no observation given")
    out = pathlib.Path(out)
    setups = {o.name: o.setup for o in observations}
    runs = plan_runs(setups, grid, seeds)
    tests = ", ".join(f"{o.name}: {o.setup.size_m:g} m, {len(o.setup.hydrophones_xyz_m)} "
                      "hydrophone(s)" for o in observations)
    print(f"identify: {len(observations)} observed test(s) ({tests}); grid {grid.shape[0]} "
          f"strengths × {grid.shape[1]} lmin × {seeds} seeds = {len(runs)} floe runs",
          file=stream)
    clock = time.perf_counter()
    observed = {o.name: channel_features(o.record, o.setup) for o in observations}
    observed_s = time.perf_counter() - clock
    results, study = simulate(runs, setups, out, scheduler=scheduler, workers=workers,
                              retries=retries, resume=resume, overwrite=overwrite,
                              stream=stream)
    simulations = Simulations(grid, seeds, runs, results)
    fitted = fit_observations(simulations, observed)
    costs = cost_shares(study, results, observed_s, time.perf_counter() - start)
    paths = [write_identified(out / IDENTIFIED_FILE, fitted, observations, observed,
                              simulations, study, truth, costs),
             write_misfit_csv(out / MISFIT_FILE, fitted, simulations, observed)]
    from .misfitplot import misfit_figure
    paths.append(misfit_figure(out / "figures" / "misfit.png", fitted, simulations, truth))
    print(summary(fitted, truth), file=stream)
    for path in paths:
        print(f"  wrote {path}", file=stream)
    return fitted, paths


def cost_shares(study, results, observed_s, wall_s):
    """Where the time went: YADE (the floe runs, their start and figures
    included), the records' transfer functions and synthesis, and the
    features, summed over the complete runs (s, and shares of their sum).
    A run kept from before (``--resume``) counts with the times it took then."""
    parts = dict.fromkeys(("yade_s", "transfer_function_s", "synthesis_s", "features_s"), 0.0)
    reused = tasks = 0
    for row in study.rows:
        record = results.get(row.row.description)
        if row.status != "complete" or record is None:
            continue
        timings = record["timings_s"]
        made = timings["transfer_function"] + timings["synthesis"] + timings["features"]
        if row.result is not None:
            wall, after = row.result.wall_s, row.result.after_s
        else:
            wall, after = float(row.kept.get("wall_time_s") or made), made
        parts["yade_s"] += wall - after
        for key in ("transfer_function", "synthesis", "features"):
            parts[f"{key}_s"] += timings[key]
        reused += bool(record["transfer_function_reused"])
        tasks += 1
    parts["features_s"] += observed_s
    total = sum(parts.values())
    shares = {k.replace("_s", "_share"): (v / total if total else 0.0) for k, v in parts.items()}
    return {**parts, **shares, "runs": tasks, "transfer_functions_reused": reused,
            "wall_s": wall_s}


def _with_interval(name, best, interval):
    return {name: best, f"{name}_lo": interval[0], f"{name}_hi": interval[1]}


def write_identified(path, fitted, observations, observed, simulations, study, truth, costs):
    """``identified.json``: the best fit and intervals, how it was reached."""
    record = {**_with_interval("strength_pa", fitted.strength_pa, fitted.strength_interval),
              **_with_interval("lmin_m", fitted.lmin_m, fitted.lmin_interval)}
    for key in DERIVED:
        best, lo, hi = fitted.derived[key]
        record.update(_with_interval(key, best, (lo, hi)))
    failed = [r for r in study.rows if r.status != "complete"]
    record.update({
        "definitions": {
            "micro_fracture_energy_j_m2": "G_f^m: energy one link dissipates by breaking, per "
                                          "unit of its cross-section, 1/2 ft eps_b l, mean "
                                          "over the links (run.json model)",
            "mean_spacing_m": "L: the paper's mean particle spacing (lmin + lmax)/2, lmax = "
                              "2 lmin",
            "mean_link_length_m": "mean length of the packing's links",
            "interval": "16th-84th percentiles (68 %) of the best fits of bootstrap "
                        "replicates: the model's mean at the best fit plus a seed's "
                        "deviation, the grid means with as many (icefrac_study.misfit)"},
        "chi2_min": fitted.chi2_min, "terms": fitted.terms,
        "degrees_of_freedom": fitted.terms - 2, "deviations_scaled_by": fitted.scale ** 0.5,
        "bootstrap_replicates": len(fitted.replicates),
        "at_grid_edge": fitted.at_edge,
        "features_left_out": fitted.left_out,
        "truth": truth,
        "grid": {"strength_pa": simulations.grid.strength_pa.tolist(),
                 "lmin_m": simulations.grid.lmin_m.tolist(), "seeds": simulations.seeds},
        "observations": [{"name": o.name, "folder": str(o.folder), "source": o.source,
                          "setup": o.setup.as_dict(),
                          "features": {n: float(untransform(n, v)) for n, v in
                                       combine(observed[o.name]).items()}}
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


def write_misfit_csv(path, fitted, simulations, observed):
    """``misfit.csv``: every observation × grid point × seed, its features (in
    their units, channels combined) and misfits: ``misfit`` of the run
    against its observation, Σ (y − s)²/(2v) over the features used, and
    ``point_misfit``, the grid point's χ² over all observations."""
    columns = ["observation", "strength_pa", "lmin_m", "seed", "status",
               *[f.name for f in FEATURES], "misfit", "point_misfit", "folder"]
    strengths, lmins = list(simulations.grid.strength_pa), list(simulations.grid.lmin_m)
    observed_values = {name: combine(per_channel) for name, per_channel in observed.items()}
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        for run in simulations.runs:
            record = simulations.results.get(run.description)
            i, j = strengths.index(run.strength_pa), lmins.index(run.lmin_m)
            row = [run.setup_name, f"{run.strength_pa:.9g}", f"{run.lmin_m:.9g}", run.seed]
            if record is None:
                writer.writerow(row + ["failed"] + [""] * (len(NAMES) + 2) + [run.folder])
                continue
            values = combine(record["channels"])
            variance = fitted.variance[run.setup_name]
            used = [k for k, n in enumerate(NAMES) if n not in fitted.left_out[run.setup_name]]
            misfit = sum((observed_values[run.setup_name][NAMES[k]] - values[NAMES[k]]) ** 2
                         / (2.0 * variance[k]) for k in used)
            writer.writerow(row + ["complete"]
                            + [f"{float(untransform(n, values[n])):.6g}" for n in NAMES]
                            + [f"{misfit:.6g}", f"{fitted.chi2[i, j]:.6g}", run.folder])
    return pathlib.Path(path)


def summary(fitted, truth=None):
    """The result in a few lines for the terminal."""
    lines = [f"identified: ft = {fitted.strength_pa / 1e6:.3f} MPa "
             f"[{fitted.strength_interval[0] / 1e6:.3f}, {fitted.strength_interval[1] / 1e6:.3f}], "
             f"lmin = {fitted.lmin_m:.3f} m [{fitted.lmin_interval[0]:.3f}, "
             f"{fitted.lmin_interval[1]:.3f}]"]
    g, s = fitted.derived["micro_fracture_energy_j_m2"], fitted.derived["mean_spacing_m"]
    lines.append(f"  G_f^m = {g[0]:.2f} J/m² [{g[1]:.2f}, {g[2]:.2f}], L̄ = {s[0]:.3f} m "
                 f"[{s[1]:.3f}, {s[2]:.3f}]; chi2_min {fitted.chi2_min:.1f} over "
                 f"{fitted.terms} terms")
    if fitted.at_edge:
        lines.append(f"  the interval of {' and '.join(fitted.at_edge)} reaches the grid's "
                     "edge: widen --vary")
    if truth:
        lines.append(f"  truth: ft = {truth['strength_pa'] / 1e6:.3f} MPa, "
                     f"lmin = {truth['lmin_m']:.3f} m")
    return "\n".join(lines)
