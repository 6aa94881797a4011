"""A size-effect report from finished floe runs (paper's Figs. 4–6, 9–13).

``python3 -m icefrac_study report out/sizes`` reads every run folder below
``out/sizes`` (a folder with ``run.json``, ``breaks.csv``, ``history.csv``,
``pressure.npz``) and writes ``report.md`` with its figures:

- peak jack force and nominal strength σN = P/(b D) against floe side D, mean
  and spread over seeds, with Bažant's law fitted (:mod:`.sizeeffect`);
- the RMS pressure histories of all sizes (Fig. 13, T̄ = 12 ms), at the real
  hydrophone distance and normalised to a common distance;
- for each size: broken links at 50 % post-peak load, load and COD histories,
  pressure history;
- a table per size, and the runs that failed and why.

Only files are read: no YADE here.
"""
from dataclasses import dataclass
import warnings
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from icefrac_acoustics.analysis import rms_history  # noqa: E402
from icefrac_acoustics.floerun import read_run  # noqa: E402
from icefrac_acoustics.medium import medium_for_run  # noqa: E402
from icefrac_acoustics.synthesis import synthesize  # noqa: E402

from .runfolder import is_staging  # noqa: E402
from .sizeeffect import fit_size_effect, nominal_strength  # noqa: E402

# The paper normalises RMS levels to one source–receiver distance; 10 m is the
# order of the 30 m floe's crack-to-hydrophone distances.
REFERENCE_DISTANCE_M = 10.0
FIELD_DATA_NOTE = ("No published peak loads of the 1993 Resolute in-situ tests "
                   "(1.8 m first-year ice, 0.5–80 m) are at hand here; not shown.")


class RunError(ValueError):
    """A run folder that cannot be used, with the reason."""


@dataclass
class Run:
    """One finished floe run, read from its folder."""

    folder: pathlib.Path
    info: dict
    breaks: dict
    history: dict
    t_s: np.ndarray
    p_pa: np.ndarray
    fs_hz: float

    @property
    def size_m(self):
        return float(self.info["floe_size_m"])

    @property
    def seed(self):
        return self.info["seed"]

    @property
    def thickness_m(self):
        return float(self.info["ice_thickness_m"])

    @property
    def peak_load_n(self):
        return float(self.info["results"]["peak_load_n"])

    def wall_time_s(self):
        """The run's own time, from its model to its last file (YADE's start not counted)."""
        return float(self.info["stages_s"]["run_s"])

    def jump_distances_m(self):
        """Slant distance from each crack jump to the hydrophone, m."""
        x, y, z = self.info["hydrophone_xyz_m"]
        r = np.hypot(x - self.breaks["x_m"], y - self.breaks["y_m"])
        return np.hypot(r, z - 0.5 * self.thickness_m)

    def record_at_distance(self, distance_m):
        """The record with every jump made as loud as if it were ``distance_m``
        from the hydrophone: its opening scaled by R/distance (spherical
        spreading); paths and reverberation stay those of its real place."""
        scaled = dict(self.breaks, opening_m=self.breaks["opening_m"]
                      * self.jump_distances_m() / distance_m)
        return synthesize(scaled, medium_for_run(self.info), self.info["hydrophone_xyz_m"], fs_hz=self.fs_hz,
                          duration_s=self.p_pa.size / self.fs_hz, progress=False)


def load_run(folder):
    """Read one run folder; raise :class:`RunError` saying what is wrong."""
    try:
        run = read_run(folder, needs=("floe_size_m", "seed", "ice_thickness_m",
                                      "hydrophone_xyz_m", "results", "stages_s"))
    except ValueError as error:
        raise RunError(str(error)) from None
    record = run.record
    return Run(run.folder, run.info, run.breaks, run.history, record.t_s, record.p_pa,
               record.fs_hz)


def build_report(root, out_dir=None, rms_window_s=0.012, expected=(), folders=None,
                 failed=()):
    """Write the report for the runs below ``root``; return (report path, failures).

    ``expected`` names run folders that should exist (for example the ``out``
    column of a ``yade-batch`` table): one that does not is a failure too.
    ``folders``, when given, are the run folders to read instead of every one
    below ``root`` (a study's rows); ``failed`` are (folder, reason) pairs of
    runs already known to have failed. Failures are (folder, reason) pairs,
    listed in the report. Hidden folders (``.name``, where a study unpacks a
    run before it swaps it in) are never read.
    """
    root = pathlib.Path(root)
    if not root.is_dir():
        raise RunError(f"{root}: no such folder")
    out_dir = pathlib.Path(out_dir) if out_dir else root / "report"
    if folders is None:
        found = {p.parent for p in root.rglob("run.json") if not is_staging(p.parent, root)}
    else:
        found = {pathlib.Path(f) for f in folders}
    folders = sorted(found | {pathlib.Path(f) for f in expected})
    if not folders and not failed:
        raise RunError(f"{root}: no run folders (none holds a run.json)")
    runs, failures = [], []
    for folder in folders:
        try:
            runs.append(load_run(folder))
        except RunError as error:
            failures.append((folder, str(error)))
    failures += [(pathlib.Path(folder), reason) for folder, reason in failed]
    if not runs:
        raise RunError(f"{root}: no finished runs; " + "; ".join(r for _, r in failures))
    out_dir.mkdir(parents=True, exist_ok=True)
    sizes = sorted({run.size_m for run in runs})
    by_size = {size: [r for r in runs if r.size_m == size] for size in sizes}

    lines = ["# Size effect: notched floes cracked by a flat jack", "",
             f"{len(runs)} finished runs at floe sides {', '.join(f'{s:g}' for s in sizes)} m "
             f"from `{root}`.", ""]
    lines += _size_effect_section(by_size, out_dir)
    lines += _rms_section(by_size, out_dir, rms_window_s)
    lines += _table_section(by_size, rms_window_s)
    for size in sizes:
        lines += _size_section(by_size[size][0], out_dir)
    lines += ["## Failed runs", ""]
    lines += ([f"- `{folder}`: {reason}" for folder, reason in failures] if failures
              else ["None."])
    report = out_dir / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report, failures


def _spacing(run):
    return run.info.get("parameters", {}).get("lmin")


def _size_effect_section(by_size, out_dir):
    runs = [r for size in sorted(by_size) for r in by_size[size]]
    # The spacing is a material property: fit only the runs that share the
    # spacing of the largest floe; others are shown, not fitted.
    spacing = _spacing(runs[-1])
    fitted = [r for r in runs if _spacing(r) == spacing]
    others = [r for r in runs if _spacing(r) != spacing]
    strength = runs[-1].info.get("parameters", {}).get("strength", 0.4e6)

    def points(group):
        d = np.array([r.size_m for r in group])
        p = np.array([r.peak_load_n for r in group])
        return d, p, nominal_strength(p, d, np.array([r.thickness_m for r in group]))

    fig, (ax_p, ax_s) = plt.subplots(1, 2, figsize=(11, 4.4))
    d, p, sigma = points(fitted)
    sizes = np.unique(d)
    for ax, values, label in ((ax_p, p, "peak jack force P (N)"),
                              (ax_s, sigma, "nominal strength σN = P/(bD) (Pa)")):
        ax.loglog(d, values, "o", color="0.6", ms=4, label="each seed")
        mean = [np.mean(values[d == s]) for s in sizes]
        spread = [np.std(values[d == s]) for s in sizes]
        ax.errorbar(sizes, mean, yerr=spread, fmt="s", color="C0", capsize=3,
                    label=f"mean ± s.d. over seeds (lmin = {spacing} m)")
        ax.set(xlabel="floe side D (m)", ylabel=label)
    if others:
        d_o, p_o, sigma_o = points(others)
        for ax, values in ((ax_p, p_o), (ax_s, sigma_o)):
            ax.loglog(d_o, values, "^", mfc="none", color="C1",
                      label="other spacing, not fitted")
    lines = ["## Peak load and nominal strength against size", ""]
    if others:
        lines += [f"Runs at a particle spacing other than lmin = {spacing} m (sides "
                  f"{', '.join(sorted({f'{r.size_m:g}' for r in others}))} m) are another "
                  "material: shown, not fitted.", ""]
    try:
        fit = fit_size_effect(d, sigma, strength)
        span = np.geomspace(min(r.size_m for r in runs) / 2, sizes.max() * 2, 100)
        ax_s.loglog(span, fit(span), "-", color="C3",
                    label=f"σN = B ft/√(1 + D/D0): B = {fit.b:.3g}, D0 = {fit.d0_m:.3g} m")
        lines += [f"Bažant's size-effect law fitted to the {len(fitted)} runs at "
                  f"lmin = {spacing} m: **B = {fit.b:.4g}**, **D0 = {fit.d0_m:.4g} m** "
                  f"(ft = {strength / 1e6:g} MPa; RMS relative misfit "
                  f"{100 * fit.rms_relative_error:.1f} %).", ""]
    except ValueError as error:
        lines += [f"Bažant's law could not be fitted: {error}.", ""]
    ax_p.set_title("Peak load")
    ax_s.set_title("Nominal strength")
    for ax in (ax_p, ax_s):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.text(0.5, 0.01, FIELD_DATA_NOTE, ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    _save(fig, out_dir / "size_effect.png", layout=False)
    lines += ["![size effect](size_effect.png)", "", FIELD_DATA_NOTE, ""]
    return lines


def _rms_section(by_size, out_dir, window_s):
    fig, (ax_real, ax_norm) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    lines = ["## RMS pressure histories (Fig. 13)", "",
             f"T̄ = {1e3 * window_s:g} ms; first seed of each size. Below, the record made "
             f"again with each crack jump as loud as if it were {REFERENCE_DISTANCE_M:g} m "
             "from the hydrophone (its opening scaled by its distance R over "
             f"{REFERENCE_DISTANCE_M:g} m, spherical spreading), so that sizes compare at one "
             "source–receiver distance.", ""]
    for size in sorted(by_size):
        run = by_size[size][0]
        t, rms = rms_history(run.p_pa, run.fs_hz, window_s)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the tails cut at the record's end, as in the run
            normalised = run.record_at_distance(REFERENCE_DISTANCE_M)
        t_n, rms_n = rms_history(normalised.p_pa, normalised.fs_hz, window_s)
        distance = np.median(run.jump_distances_m()) if run.breaks["t_s"].size else np.nan
        ax_real.plot(t, rms, lw=0.7, label=f"{size:g} m (median R = {distance:.1f} m)")
        ax_norm.plot(t_n, rms_n, lw=0.7, label=f"{size:g} m")
    ax_real.set(ylabel="RMS pressure (Pa)", title="at the hydrophone")
    ax_norm.set(xlabel="time t (s)", ylabel=f"RMS at {REFERENCE_DISTANCE_M:g} m (Pa)",
                title=f"normalised to {REFERENCE_DISTANCE_M:g} m")
    for ax in (ax_real, ax_norm):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    _save(fig, out_dir / "rms_sizes.png")
    return lines + ["![RMS histories](rms_sizes.png)", ""]


def _table_section(by_size, window_s):
    lines = ["## Runs by size (mean over seeds)", "",
             "| side (m) | seeds | particles | links | breaks | Σ jump length (m) | "
             "peak load (N) | time of peak (s) | RMS max (Pa) | wall time (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for size in sorted(by_size):
        runs = by_size[size]
        mean = lambda values: float(np.mean(values))  # noqa: E731
        rms_max = mean([rms_history(r.p_pa, r.fs_hz, window_s)[1].max(initial=0.0)
                        for r in runs])
        lines.append(
            f"| {size:g} | {len(runs)} | {mean([r.info['model']['particles'] for r in runs]):.0f} "
            f"| {mean([r.info['model']['links'] for r in runs]):.0f} "
            f"| {mean([r.breaks['t_s'].size for r in runs]):.0f} "
            f"| {mean([r.breaks['length_m'].sum() for r in runs]):.1f} "
            f"| {mean([r.peak_load_n for r in runs]):.4g} "
            f"| {mean([r.info['results']['peak_time_s'] for r in runs]):.3f} "
            f"| {rms_max:.3g} | {mean([r.wall_time_s() for r in runs]):.1f} |")
    return lines + [""]


def _size_section(run, out_dir):
    size = run.size_m
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    ax_pattern, ax_load, ax_cod, ax_p = axes.ravel()
    t50 = run.info["results"].get("half_post_peak_time_s")
    shown = run.breaks["t_s"] <= (t50 if t50 is not None else np.inf)
    b = {k: v[shown] for k, v in run.breaks.items()}
    half = 0.5 * b["length_m"]
    ax_pattern.plot(np.stack([b["x_m"] - half * b["nx"], b["x_m"] + half * b["nx"]]),
                    np.stack([b["y_m"] - half * b["ny"], b["y_m"] + half * b["ny"]]),
                    color="C3", lw=1.2)
    notch = run.info.get("notch_m", size / 3.0)
    ax_pattern.plot([0, notch], [size / 2, size / 2], color="k", lw=2)
    ax_pattern.set(xlim=(0, size), ylim=(0, size), aspect="equal", xlabel="x (m)",
                   ylabel="y (m)", title=f"broken links at {'50 % post-peak' if t50 else 'end'}"
                   f" ({shown.sum()} links)")
    h = run.history
    ax_load.plot(h["t_s"], h["jack_force_n"], lw=0.8)
    ax_load.set(xlabel="time t (s)", ylabel="jack force P (N)", title="load (Fig. 5)")
    ax_cod.plot(h["t_s"], 1e3 * h["cod_m"], lw=0.8, label="COD")
    if "cod_target_m" in h:
        ax_cod.plot(h["t_s"], 1e3 * h["cod_target_m"], "--", lw=0.8, label="ramp")
    ax_cod.set(xlabel="time t (s)", ylabel="COD (mm)", title="crack opening at a0/5 (Fig. 6)")
    ax_cod.legend(fontsize=7)
    ax_p.plot(run.t_s, run.p_pa, lw=0.5)
    ax_p.set(xlabel="time t (s)", ylabel="pressure p (Pa)", title="hydrophone (Figs. 9, 11, 12)")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    fig.suptitle(f"{size:g} m floe, seed {run.seed}")
    name = f"floe_{size:g}m.png"
    _save(fig, out_dir / name)
    return [f"## {size:g} m floe", "", f"Seed {run.seed}, folder `{run.folder}`.", "",
            f"![{size:g} m floe]({name})", ""]


def _save(fig, path, layout=True):
    if layout:
        fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
