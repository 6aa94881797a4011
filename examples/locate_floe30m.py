"""The 30 m floe heard by four hydrophones, and its acoustic-emission catalogue read back.

Reads a finished floe run (``breaks.csv``, ``history.csv`` and ``run.json``,
made by ``yade -n -x yade_scripts/floe30m.py``), synthesises its record at
four hydrophones 1.75 m off the middle of each side, 5 m deep (the paper's
hydrophone is the first), adds ambient noise (flat, 80 dB re 1 µPa²/Hz;
seeded), and makes the catalogue from the noisy record alone: every crack
jump located, sized, counted (Gutenberg–Richter), the crack front; then sets
it against the run's breaks. Writes the record (``OUT/``) and the catalogue
(``OUT/catalogue/``), copies its three figures into ``docs/`` and prints the
numbers docs/catalogue.md quotes:

    /usr/bin/python3 examples/locate_floe30m.py [--run out/floe30m] [--out DIR]

Locations are of where each jump's first sound comes from (for the
synthetic source, (α₁/c)·L/2 behind the link's midpoint, see
:func:`icefrac_acoustics.compare.first_sound_points`), and errors are
against that point.
"""
import argparse
import pathlib
import shutil

import numpy as np

from icefrac_acoustics import read_breaks, source_for_run, synthesize
from icefrac_acoustics.catalogue import catalogue
from icefrac_acoustics.compare import jump_snr_db
from icefrac_acoustics.detect import pick_record
from icefrac_acoustics.floerun import read_history, read_run_json
from icefrac_acoustics.medium import medium_for_run
from icefrac_acoustics.noise import AmbientNoise, add_noise
from icefrac_acoustics.output import write_catalogue, write_record
from icefrac_acoustics.sizes import SizeModel

ARRAY = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 5.0],
                  [15.0, -1.75, 5.0]])
NOISE = AmbientNoise(80.0, "flat", seed=1)
DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=pathlib.Path, default=pathlib.Path("out/floe30m"),
                        help="finished floe run folder (default out/floe30m)")
    parser.add_argument("--out", type=pathlib.Path,
                        default=pathlib.Path("out/floe30m_array4"),
                        help="output folder (default out/floe30m_array4)")
    args = parser.parse_args(argv)
    run = read_run_json(args.run / "run.json", complete=True)
    breaks = read_breaks(args.run / "breaks.csv")
    history = read_history(args.run / "history.csv")
    medium = medium_for_run(run)
    size, notch = run["floe_size_m"], run["notch_m"]
    source, _ = source_for_run(run)     # the floe's own crack speed
    record = add_noise(synthesize(breaks, medium, ARRAY, fs_hz=20000.0,
                                  duration_s=run["parameters"]["duration"], source=source,
                                  progress=False), NOISE)
    write_record(record, args.out)
    noise = pick_record(record).noise_pa2
    loudness = jump_snr_db(breaks, medium, ARRAY, noise, source=source)
    found = catalogue(record, medium, region=(0.0, size, 0.0, size), breaks=breaks,
                      history=history, notch_tip_xy=run["notch_tip_m"], snr_db=loudness,
                      sizes=SizeModel(jump_length_m=run["model"]["mean_link_length_m"],
                                      source=source), progress=False)
    paths = write_catalogue(found, args.out / "catalogue", floe=(size, notch), breaks=breaks,
                            inputs={"run": str(args.run), "noise": NOISE.as_dict()})
    for name in ("catalogue.png", "magnitude_frequency.png", "b_value.png"):
        shutil.copyfile(args.out / "catalogue" / "figures" / name, DOCS / f"floe30m_{name}")

    c = found.summary["comparison_with_breaks"]
    w, a = c["well_heard"], c["all"]
    timings = found.location.meta["timings_s"]
    print(f"{args.run}: {c['jumps']} crack jumps in {c['bursts']} bursts (gaps > "
          f"{1e3 * c['burst_gap_s']:g} ms; {c['jumps_hidden_in_bursts']} jumps hidden in "
          f"them); record at 4 hydrophones, {NOISE.level_db:g} dB re 1 µPa²/Hz "
          f"{NOISE.spectrum}; located in {sum(timings.values()):.1f} s")
    print(f"  {c['located_events']} events: {a['located']} of {a['bursts']} bursts located, "
          f"{w['located']} of {w['bursts']} well heard (>= {w['channels']} channels at >= "
          f"{w['snr_db']:g} dB), {c['false_events']} false; error median "
          f"{w['error_m_median']:.2f} m, p90 {w['error_m_p90']:.2f} m, within 1 m "
          f"{100 * w['within_1m']:.0f} %; inside the 95 % ellipse {100 * c['in_95_ellipse']:.0f} %")
    for part in ("record", "breaks"):
        s = found.summary["statistics"][part]
        b = (f"b {s['b']:.2f} [{s['b_lo']:.2f}, {s['b_hi']:.2f}]" if s["b"] is not None
             else f"no b ({s['note']})")
        print(f"  {part}: {s['events']} events, Mc {s['mc']:.1f}, {b}")
    front = found.summary["crack_front"]["against_breaks"]
    print(f"  crack tip error median {front['tip_error_m_median']:.2f} m, within 1.5 m "
          f"{100 * front['tip_within_fraction']:.0f} %; speed {front['speed_m_s']} m/s "
          f"against the break log's {front['true_speed_m_s']:.0f} m/s "
          f"({found.summary['crack_front']['speed_pairs']} pairs of located jumps < 10 ms apart)")
    for path in paths:
        print(f"  wrote {path}")


if __name__ == "__main__":
    main()
