"""Elasticity and wave speed of the lattice, measured in YADE."""
import json
import os

import numpy as np
import pytest

from conftest import HERE, run_yade


def _run(mode, tmp_path):
    out = tmp_path / f"{mode}.json"
    run_yade(os.path.join(HERE, "yade_elastic.py"), mode, out, cwd=tmp_path)
    return json.loads(out.read_text())


def test_uniaxial_modulus_in_yade_matches_the_reported_one(tmp_path):
    """YADE's quasi-static tension gives the static lattice's E and ν.

    The static values are what a run reports in run.json ("lattice_young_pa",
    "lattice_poisson"); agreement checks the cross-sections, stiffnesses and
    the normal-only law as YADE applies them.
    """
    r = _run("uniaxial", tmp_path)
    assert r["right_disp"] == pytest.approx(r["delta"], rel=1e-6)
    assert r["young_yade"] == pytest.approx(r["young_static"], rel=0.03)
    assert r["poisson_yade"] == pytest.approx(r["poisson_static"], abs=0.02)


def _peak_time(v, dt):
    """Time of the largest sample, refined by a parabola through its neighbours."""
    i = int(np.argmax(v))
    a, b, c = v[i - 1], v[i], v[i + 1]
    return (i + 0.5 * (a - c) / (a - 2 * b + c)) * dt


def test_pulse_crosses_at_the_longitudinal_wave_speed(tmp_path):
    """A plane pulse travels at √(E/(ρ(1−ν²))) of the lattice, within 10 %."""
    r = _run("wave", tmp_path)
    vx = np.array(r["vx"])
    t1, t2 = _peak_time(vx[:, 0], r["dt"]), _peak_time(vx[:, 1], r["dt"])
    speed = (r["station_x"][1] - r["station_x"][0]) / (t2 - t1)
    predicted = np.sqrt(r["young_static"] / (r["density"] * (1 - r["poisson_static"] ** 2)))
    assert speed == pytest.approx(predicted, rel=0.10)
    # the pulse arrives, not noise: the far station sees most of the amplitude
    assert vx[:, 1].max() > 0.5 * vx[:, 0].max()
