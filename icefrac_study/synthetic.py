"""Synthetic observations: a floe run at known values, heard at a test's hydrophones.

What a field team would hand over, made by the model itself, so that an
identification can be checked against the truth: YADE runs the floe (as a
subprocess) with the test's geometry and loading at the given strength,
spacing and seed; its record is made at the test's hydrophones and sampling
rate radiating at the floe's own crack speed, as a real crack radiates at its
own (:func:`icefrac_acoustics.source_for_run`), with ambient noise of a given
level when asked; the folder gets ``observation.json`` and ``pressure.npz``
(:func:`.observation.write_observation`: the record only, its noise level is
for the identification to measure) and the truth in ``truth.json``. The floe
run goes in ``floe/``, or in a folder of its own shared by several
observations of one floe (heard in different noise).
"""
import json
import pathlib
import subprocess

from icefrac_acoustics import AmbientNoise, source_for_run
from icefrac_acoustics.floerun import completion

from .observation import write_observation
from .simulate import run_record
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


def floe_run(folder, setup, strength_pa, lmin_m, seed, yade="yade", script=None):
    """The run of ``setup`` at these values in ``folder``, made unless a
    complete one with these inputs is there; returns its ``run.json``."""
    folder = pathlib.Path(folder)
    wanted = {**setup.floe_options(), "strength": strength_pa, "lmin": lmin_m, "seed": seed}
    info, _ = completion(folder)
    if info is not None and all(info["parameters"].get(k) == v for k, v in wanted.items()):
        return info
    done = subprocess.run(floe_command(setup, strength_pa, lmin_m, seed, folder, yade, script),
                          capture_output=True, text=True)
    if done.returncode != 0:
        tail = "\n".join((done.stdout + done.stderr).strip().splitlines()[-10:])
        raise RuntimeError(f"the floe run in {folder} failed (exit {done.returncode}):\n{tail}")
    return completion(folder)[0]


def make_observation(folder, setup, strength_pa, lmin_m, seed, noise_db=None, floe=None,
                     yade="yade", script=None):
    """Write a synthetic observation of ``setup`` at ``strength_pa``, ``lmin_m``
    and ``seed`` into ``folder``, heard in flat ambient noise of ``noise_db``
    (dB re 1 µPa²/Hz, seeded by ``seed``; None: none); the floe run goes in
    ``floe`` (default ``folder/floe``). Returns the folder."""
    folder = pathlib.Path(folder)
    floe = folder / "floe" if floe is None else pathlib.Path(floe)
    run = floe_run(floe, setup, strength_pa, lmin_m, seed, yade, script)
    source, _ = source_for_run(run)
    noise = None if noise_db is None else AmbientNoise(noise_db, seed=seed)
    record = run_record(floe, setup, source, noise)
    write_observation(folder, setup, record.channels)
    model = run["model"]
    truth = {"strength_pa": strength_pa, "lmin_m": lmin_m, "seed": seed,
             "micro_fracture_energy_j_m2": model["micro_fracture_energy_j_m2"],
             "mean_spacing_m": model["mean_spacing_m"],
             "mean_link_length_m": model["mean_link_length_m"],
             "breaks": run["results"]["breaks"], "crack_speed_m_s": source.crack_speed_m_s,
             "noise_db_re_1upa2_per_hz": noise_db, "floe": str(floe)}
    (folder / TRUTH_FILE).write_text(json.dumps(truth, indent=2) + "\n")
    return folder
