"""The 30 m floe heard by four hydrophones, and its crack jumps located from the record.

Reads a finished floe run (``breaks.csv`` and ``run.json``, made by
``yade -n -x yade_scripts/floe30m.py``), synthesises its record at four
hydrophones 1.75 m off the middle of each side, 5 m deep (the paper's
hydrophone is the first), adds the sea's ambient noise (Knudsen's spectrum,
60 dB re 1 µPa²/Hz at 1 kHz, between sea states 1 and 2; seeded), locates the crack
jumps from the noisy record alone and compares them with the run's breaks.
Writes the record (``OUT/``), the located jumps (``OUT/located/``) and a
``summary.json``, copies the figure to ``docs/floe30m_located.png`` and
prints the numbers docs/acoustics.md quotes:

    /usr/bin/python3 examples/locate_floe30m.py [--run out/floe30m] [--out DIR]

Errors are given against each jump's link midpoint (``breaks.csv``), against
its start (where its crack front, and its sound, begin) and against the
point the synthetic source's first sound appears to come from: the source
model (the paper's eq. 8) delays each jump's sound by L cosΦ/2c against its
midpoint with the water's speed c, which a first arrival through the ice,
with slowness about 1/α₁, reads as a source (α₁/c)·L/2 behind the midpoint.
"""
import argparse
import json
import pathlib
import shutil
import time

import numpy as np

from icefrac_acoustics import read_breaks, source_for_run, synthesize
from icefrac_acoustics.compare import error_to_first_sound, match_breaks, summary
from icefrac_acoustics.locate import locate
from icefrac_acoustics.medium import medium_for_run
from icefrac_acoustics.noise import AmbientNoise, add_noise
from icefrac_acoustics.output import write_located, write_record

ARRAY = np.array([[31.75, 15.0, 5.0], [-1.75, 15.0, 5.0], [15.0, 31.75, 5.0],
                  [15.0, -1.75, 5.0]])
NOISE = AmbientNoise(60.0, "knudsen", seed=1)
DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=pathlib.Path, default=pathlib.Path("out/floe30m"),
                        help="finished floe run folder (default out/floe30m)")
    parser.add_argument("--out", type=pathlib.Path,
                        default=pathlib.Path("out/floe30m_array4"),
                        help="output folder (default out/floe30m_array4)")
    args = parser.parse_args(argv)
    run = json.loads((args.run / "run.json").read_text())
    breaks = read_breaks(args.run / "breaks.csv")
    medium = medium_for_run(run)
    size, notch = run["floe_size_m"], run["notch_m"]

    clock = time.perf_counter()
    source, _ = source_for_run(run)     # the floe's own crack speed
    record = add_noise(synthesize(breaks, medium, ARRAY, fs_hz=20000.0,
                                  duration_s=run["parameters"]["duration"], source=source,
                                  progress=False),
                       NOISE)
    synth_s = time.perf_counter() - clock
    write_record(record, args.out)
    clock = time.perf_counter()
    location = locate(record, medium, region=(0.0, size, 0.0, size))
    locate_s = time.perf_counter() - clock
    paths = write_located(location, args.out / "located", ARRAY, floe=(size, notch),
                          breaks=breaks, inputs={"run": str(args.run), "noise": NOISE.as_dict()})

    matches = match_breaks(location.located, breaks)
    apparent = error_to_first_sound(location.located, breaks, matches, medium)
    result = summary(location.located, breaks, matches, location.unlocated["t_first_s"])
    result.update({
        "error_to_first_sound_m_quartiles": ([float(v) for v in np.percentile(apparent,
                                                                              [25, 50, 75])]
                                             if apparent.size else None),
        "unlocated_reasons": {reason: location.unlocated["reason"].count(reason)
                              for reason in sorted(set(location.unlocated["reason"]))},
        "seafloor_path_groups": location.meta["seafloor_path_groups"],
        "noise": NOISE.as_dict(), "hydrophones_xyz_m": ARRAY.tolist(),
        "run": str(args.run), "timings_s": {"synthesis": synth_s, "location": locate_s},
    })
    (args.out / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    DOCS.mkdir(exist_ok=True)
    shutil.copyfile(paths[-1], DOCS / "floe30m_located.png")

    q = result["error_m_quartiles"]
    print(f"{args.run}: {result['jumps']} crack jumps in {result['bursts']} bursts "
          f"(gaps > {1e3 * result['burst_gap_s']:g} ms); record at 4 hydrophones with "
          f"{NOISE.level_db:g} dB re 1 µPa²/Hz {NOISE.spectrum} noise ({synth_s:.1f} s), "
          f"located in {locate_s:.1f} s")
    print(f"  located {result['located']}: {result['matched']} matched to a true jump "
          f"({100 * result['fraction_of_jumps_located']:.0f} % of the jumps; "
          f"{result['bursts_with_a_located_jump']} of {result['bursts']} bursts; "
          f"{result['bursts_detected']} bursts detected), "
          f"{result['located_without_a_true_jump']} without one")
    if q:
        s = result["error_to_start_m_quartiles"]
        a = result["error_to_first_sound_m_quartiles"]
        dt = result["dt_s_quartiles"]
        print(f"  error to the link midpoint: median {q[1]:.2f} m (quartiles {q[0]:.2f}–"
              f"{q[2]:.2f}); to the jump's start {s[1]:.2f} m; to where the synthetic "
              f"first sound comes from {a[1]:.2f} m; origin time {1e3 * dt[1]:+.3f} ms")
    print(f"  not located: {result['unlocated_reasons']}; "
          f"{result['seafloor_path_groups']} groups of seafloor paths recognised")
    for path in paths + [DOCS / "floe30m_located.png", args.out / "summary.json"]:
        print(f"  wrote {path}")


if __name__ == "__main__":
    main()
