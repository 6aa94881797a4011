"""Synthetic observations: a floe run at known values, heard at a test's hydrophones.

What a field team would hand over, made by the model itself, so that an
identification can be checked against the truth: YADE runs the floe (as a
subprocess) with the test's geometry and loading at the given strength,
spacing and seed; :func:`icefrac_acoustics.synthesize` makes its record at the
test's hydrophones and sampling rate; the folder gets ``observation.json``
and ``pressure.npz`` (:func:`.observation.write_observation`), the run in
``floe/`` and the truth in ``truth.json``.
"""
import json
import pathlib
import subprocess
import warnings

import numpy as np

from icefrac_acoustics import read_breaks, source_for_run, synthesize

from .observation import write_observation
from .task import default_script

TRUTH_FILE = "truth.json"


def floe_command(setup, strength_pa, lmin_m, seed, out, yade="yade", script=None):
    """The YADE command line of a floe run of ``setup`` at these values, without
    its own acoustics."""
    options = {"size": setup.size_m, "notch": setup.notch_m, "thickness": setup.thickness_m,
               "cod-rate": setup.cod_rate_m_s, "duration": setup.duration_s,
               "strength": strength_pa, "lmin": lmin_m, "seed": seed}
    return [yade, "--threads=1", "-n", "-x", str(script or default_script()),
            *[x for name, value in options.items() for x in (f"--{name}", repr(value))],
            "--no-acoustics", "--out", str(out)]


def make_observation(folder, setup, strength_pa, lmin_m, seed, yade="yade", script=None):
    """Write a synthetic observation of ``setup`` at ``strength_pa``, ``lmin_m``
    and ``seed`` into ``folder``; return the folder."""
    folder = pathlib.Path(folder)
    run_dir = folder / "floe"
    done = subprocess.run(floe_command(setup, strength_pa, lmin_m, seed, run_dir, yade, script),
                          capture_output=True, text=True)
    if done.returncode != 0:
        tail = "\n".join((done.stdout + done.stderr).strip().splitlines()[-10:])
        raise RuntimeError(f"the floe run for {folder} failed (exit {done.returncode}):\n{tail}")
    run = json.loads((run_dir / "run.json").read_text())
    events = read_breaks(run_dir / "breaks.csv")
    inside = events["t_s"] < setup.samples / setup.fs_hz
    source, _ = source_for_run(run)
    with warnings.catch_warnings():  # windows of the last jumps cut at the end, as observed
        warnings.simplefilter("ignore")
        record = synthesize({name: column[inside] for name, column in events.items()},
                            setup.medium(), np.array(setup.hydrophones_xyz_m), fs_hz=setup.fs_hz,
                            duration_s=setup.samples / setup.fs_hz, source=source,
                            progress=False)
    write_observation(folder, setup, record.channels)
    model = run["model"]
    truth = {"strength_pa": strength_pa, "lmin_m": lmin_m, "seed": seed,
             "micro_fracture_energy_j_m2": model["micro_fracture_energy_j_m2"],
             "mean_spacing_m": model["mean_spacing_m"],
             "mean_link_length_m": model["mean_link_length_m"],
             "breaks": run["results"]["breaks"], "crack_speed_m_s": source.crack_speed_m_s}
    (folder / TRUTH_FILE).write_text(json.dumps(truth, indent=2) + "\n")
    return folder
