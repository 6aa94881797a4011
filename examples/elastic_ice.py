"""What the elastic plate changes: fluid and elastic ice side by side at the paper's hydrophone.

Makes docs/elastic_one_jump.png (one 1.2 m jump 21.75 m from the hydrophone,
5 m deep: pressure, spectrum, spectrogram), docs/elastic_orientation.png
(the same jump heard at 0°, 45° and 90° to its crack's normal) and, from a
floe run (the README's first command's out/floe30m, or any folder with
breaks.csv and run.json), docs/elastic_floe30m.png (its whole record), and prints the
numbers docs/acoustics.md quotes: levels in octave bands, the peak and RMS
pressures, the first arrivals, the difference of the crack spread over the
thickness from a point at mid-thickness, and the cost of each record.

    /usr/bin/python3 examples/elastic_ice.py out/floe30m
"""
import os
import pathlib
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from icefrac_acoustics import (CrackSource, Medium, source_for_run, spectrogram_db,  # noqa: E402
                               spectrum, synthesize)
from icefrac_acoustics.floerun import RUN_FILE, read_run_json  # noqa: E402

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"
HYDROPHONE = (31.75, 15.0, 5.0)
FS = 20000.0
FLUID, ELASTIC = "fluid ice (the paper's)", "elastic ice"
BANDS_HZ = [(11, 22), (22, 44), (44, 88), (88, 177), (177, 355), (355, 710), (710, 1420),
            (1420, 2840), (2840, 5680), (5680, 8000)]


def one_jump(normal_deg=90.0, t_s=0.005):
    """A 1.2 m jump at (10, 15) m opening by 0.1 mm, running along +x toward
    the hydrophone; its normal ``normal_deg`` from +x (90°: the crack's own)."""
    a = np.radians(normal_deg)
    one = lambda v: np.array([float(v)])  # noqa: E731
    return {"t_s": one(t_s), "iter": one(0), "id1": one(0), "id2": one(1), "x_m": one(10.0),
            "y_m": one(15.0), "length_m": one(1.2), "nx": one(np.cos(a)), "ny": one(np.sin(a)),
            "tx": one(1.0), "ty": one(0.0), "opening_m": one(1e-4), "energy_j": one(1.0)}


def band_levels(p, fs):
    f, spec = spectrum(p, fs)
    power = np.abs(spec) ** 2
    return [10 * np.log10(power[(f >= a) & (f < b)].sum()) for a, b in BANDS_HZ]


def levels(rec):
    return (f"peak {np.abs(rec.p_pa).max():.1f} Pa, RMS {np.sqrt(np.mean(rec.p_pa ** 2)):.2f} Pa")


def first_arrival(t, p, fraction=0.01):
    return t[np.argmax(np.abs(p) > fraction * np.abs(p).max())]


def panels(axes, records, label_time, t_max):
    for (name, rec), color in zip(records.items(), ("C0", "C3", "C2")):
        axes[0].plot(rec.t_s * 1e3, rec.p_pa, color=color, lw=0.8, label=name)
        f, spec = spectrum(rec.p_pa, rec.fs_hz)
        keep = f > 5
        axes[1].semilogx(f[keep], 20 * np.log10(np.abs(spec[keep]) + 1e-30), color=color,
                         lw=0.8, label=name)
    axes[0].set(xlabel=label_time, ylabel="pressure, Pa", xlim=(0, t_max))
    axes[1].set(xlabel="frequency, Hz", ylabel="spectrum, dB re 1 Pa/Hz", xlim=(5, FS / 2))
    axes[0].legend(loc="upper right")
    for ax in axes:
        ax.grid(alpha=0.3)


def spectrograms(axes, records):
    levels = []
    for rec in records.values():
        f, t, db = spectrogram_db(rec.p_pa, rec.fs_hz)
        levels.append((f, t, db))
    top = max(db.max() for _, _, db in levels)
    for ax, (name, _), (f, t, db) in zip(axes, records.items(), levels):
        mesh = ax.pcolormesh(t, f, db, vmin=top - 60, vmax=top, shading="auto", cmap="magma")
        ax.set(title=name, xlabel="time, s", ylabel="frequency, Hz", yscale="log",
               ylim=(20, FS / 2))
    plt.colorbar(mesh, ax=axes, label="dB re 1 µPa²/Hz")


def timed(events, medium, **kwargs):
    start = time.process_time()
    rec = synthesize(events, medium, HYDROPHONE, fs_hz=FS, progress=False, **kwargs)
    return rec, time.process_time() - start


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    fluid, elastic = Medium.default(), Medium.default(ice="elastic")
    kwargs = dict(duration_s=0.25, source=CrackSource())
    jump = {FLUID: timed(one_jump(), fluid, **kwargs)[0],
            ELASTIC: timed(one_jump(), elastic, **kwargs)[0]}
    fig = plt.figure(figsize=(11, 7.5), constrained_layout=True)
    top, bottom = fig.subfigures(2, 1)
    panels(top.subplots(1, 2), jump, "time, ms", 60)
    spectrograms(bottom.subplots(1, 2, sharey=True), jump)
    fig.suptitle("One 1.2 m jump, 21.75 m from the hydrophone (5 m deep), heard along the "
                 "crack (90° to its normal)")
    fig.savefig(DOCS / "elastic_one_jump.png", dpi=110)
    print("one jump: peak, RMS (Pa), first arrival (ms), octave-band levels (dB re 1 Pa²/Hz²):")
    for name, rec in jump.items():
        print(f"  {name}: {levels(rec)}, first {1e3 * first_arrival(rec.t_s, rec.p_pa):.2f} ms; "
              "bands " + " ".join(f"{lvl:.1f}" for lvl in band_levels(rec.p_pa, FS)))
    print("  bands (Hz): " + " ".join(f"{a}-{b}" for a, b in BANDS_HZ))
    point = synthesize(one_jump(), elastic, HYDROPHONE, fs_hz=FS, progress=False,
                       source_depth_m=0.875, **kwargs)
    spread = jump[ELASTIC].p_pa
    print(f"  the crack spread over the thickness against a point at mid-thickness: "
          f"{np.abs(point.p_pa - spread).max() / np.abs(spread).max():.3f} of the peak; bands "
          + " ".join(f"{a - b:+.1f}" for a, b in zip(band_levels(point.p_pa, FS),
                                                      band_levels(spread, FS))))

    # the hydrophone lies along +x: a normal at a° from +x is a° from the direction to it
    turned = {f"{angle:.0f}° to the normal": synthesize(one_jump(angle), elastic, HYDROPHONE,
                                                         fs_hz=FS, progress=False, **kwargs)
              for angle in (0.0, 45.0, 90.0)}
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    panels(axes, turned, "time, ms", 60)
    fig.suptitle("Elastic ice: the same jump heard at 0°, 45° and 90° to its crack's normal")
    fig.savefig(DOCS / "elastic_orientation.png", dpi=110)
    print("orientation: peak, RMS (Pa), octave-band levels:")
    for name, rec in turned.items():
        print(f"  {name}: {levels(rec)}; bands "
              + " ".join(f"{lvl:.1f}" for lvl in band_levels(rec.p_pa, FS)))

    if argv:
        folder = pathlib.Path(argv[0])
        run = read_run_json(folder / RUN_FILE, complete=True)
        source, _ = source_for_run(run)
        floe = {}
        cost = {}
        for name, medium in ((FLUID, fluid), (ELASTIC, elastic)):
            floe[name], cost[name] = timed(folder / "breaks.csv", medium, duration_s=None,
                                           source=source)
        fig = plt.figure(figsize=(11, 7.5), constrained_layout=True)
        top, bottom = fig.subfigures(2, 1)
        panels(top.subplots(1, 2), floe, "time, ms", 1e3 * floe[FLUID].t_s[-1])
        spectrograms(bottom.subplots(1, 2, sharey=True), floe)
        fig.suptitle(f"The {run['floe_size_m']:g} m floe's record (seed {run['seed']}), "
                     "at the paper's hydrophone")
        fig.savefig(DOCS / "elastic_floe30m.png", dpi=110)
        print(f"floe record ({folder}): peak, RMS (Pa), octave-band levels, CPU time (s):")
        for name, rec in floe.items():
            print(f"  {name}: {levels(rec)}; bands "
                  + " ".join(f"{lvl:.1f}" for lvl in band_levels(rec.p_pa, FS))
                  + f"; {cost[name]:.2f} s")
        print(f"  elastic / fluid cost: {cost[ELASTIC] / cost[FLUID]:.2f}")


if __name__ == "__main__":
    main()
