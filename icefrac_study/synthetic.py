"""Synthetic observations: a floe run at known values, heard at a test's hydrophones.

What a field team would hand over, made by the model itself, so that an
identification can be checked against the truth: YADE runs the floe (as a
subprocess) with the test's geometry and loading at the given strength,
spacing and seed; its record is made at the test's hydrophones and sampling
rate as every simulated record of an identification is (:data:`.simulate.SOURCE`,
:mod:`.recording`); the folder gets ``observation.json``
and ``pressure.npz`` (:func:`.observation.write_observation`), the run in
``floe/`` and the truth in ``truth.json``.
"""
import json
import pathlib
import subprocess

from .observation import write_observation
from .simulate import SOURCE, run_record
from .task import default_script

TRUTH_FILE = "truth.json"


def floe_command(setup, strength_pa, lmin_m, seed, out, yade="yade", script=None):
    """The YADE command line of a floe run of ``setup`` at these values, without
    its own acoustics."""
    options = {**setup.floe_options(), "strength": strength_pa, "lmin": lmin_m, "seed": seed}
    return [yade, "--threads=1", "-n", "-x", str(script or default_script()),
            *[x for name, value in options.items()
              for x in (f"--{name.replace('_', '-')}", repr(value))],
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
    record, run, _, _ = run_record(run_dir, setup)
    write_observation(folder, setup, record.channels)
    model = run["model"]
    truth = {"strength_pa": strength_pa, "lmin_m": lmin_m, "seed": seed,
             "micro_fracture_energy_j_m2": model["micro_fracture_energy_j_m2"],
             "mean_spacing_m": model["mean_spacing_m"],
             "mean_link_length_m": model["mean_link_length_m"],
             "breaks": run["results"]["breaks"], "crack_speed_m_s": SOURCE.crack_speed_m_s,
             "floe_crack_speed_m_s": run["crack_path"]["whole_record"]["speed_m_s"]}
    (folder / TRUTH_FILE).write_text(json.dumps(truth, indent=2) + "\n")
    return folder
