"""One link in YADE traces the paper's triangle and compression cap, and the
break engine logs its rupture once, in the step it happens."""
import json
import os

import numpy as np
import pytest

from conftest import HERE
from icefloe import links
from icefrac_acoustics.events import read_breaks


@pytest.fixture(scope="module")
def onelink(tmp_path_factory):
    from conftest import run_yade
    d = tmp_path_factory.mktemp("onelink")
    run_yade(os.path.join(HERE, "yade_onelink.py"), d / "rec.json", d / "breaks.csv", cwd=d)
    rec = json.loads((d / "rec.json").read_text())
    rec = {k: np.asarray(v) if isinstance(v, list) else v for k, v in rec.items()}
    return rec, read_breaks(d / "breaks.csv")


def test_tension_traces_the_triangle(onelink):
    r, _ = onelink
    A, ft, E, duct = r["area"], r["strength"], r["young"], r["ductility"]
    alive = r["pull_real"]
    eps, force = r["pull_eps"][alive], r["pull_force"][alive]
    expected = links.triangle_force(eps, ft, E, duct, A)
    assert np.max(np.abs(force - expected)) < 1e-6 * ft * A
    # the peak is ft·A at εp, reached within one strain increment
    de = np.max(np.diff(r["pull_eps"]))
    assert force.max() == pytest.approx(ft * A, abs=E * de * A)
    assert eps[np.argmax(force)] == pytest.approx(ft / E, abs=de)
    # force falls to zero at εb = 1.2 εp, where the link goes
    assert eps.max() <= duct * ft / E + 1e-15
    # its last force before breaking is within one step of the softening slope
    assert 0 <= force[-1] <= 1.001 * ft * A * de / ((duct - 1) * ft / E)


def test_link_disappears_once_and_is_logged_in_that_step(onelink):
    r, breaks = onelink
    alive = r["pull_real"]
    first_dead = int(np.argmin(alive))
    assert not alive[first_dead:].any() and alive[:first_dead].all()
    assert len(breaks["t_s"]) == 1
    assert breaks["iter"][0] == r["iter"][first_dead]
    assert r["pull_eps"][first_dead] > r["ductility"] * r["strength"] / r["young"]
    assert (breaks["id1"][0], breaks["id2"][0]) == (0, 1)
    de = np.max(np.diff(r["pull_eps"]))
    assert breaks["opening_m"][0] == pytest.approx(
        r["ductility"] * r["strength"] / r["young"] * r["length"], abs=de * r["length"])
    # energy: the triangle's area ½ ft A εb L, against the recorded curve's area
    area_curve = np.trapz(r["pull_force"][:first_dead + 1],
                          r["pull_eps"][:first_dead + 1] * r["length"])
    assert breaks["energy_j"][0] == pytest.approx(r["energy"])
    assert breaks["energy_j"][0] == pytest.approx(area_curve, rel=0.01)
    # the crack jump crosses the link: perpendicular to it
    assert abs(breaks["nx"][0]) == pytest.approx(1.0) and abs(breaks["ty"][0]) == pytest.approx(1.0)


def test_compression_cap_with_plateau(onelink):
    r, _ = onelink
    A, ft, E, fc = r["area"], r["strength"], r["young"], r["compression"] * r["strength"]
    eps, force = r["push_eps"], r["push_force"]
    elastic = eps > -fc / E
    assert np.allclose(force[elastic], E * eps[elastic] * A, rtol=1e-9, atol=1e-6 * ft * A)
    assert eps.min() < -1.5 * fc / E        # pushed well past the cap
    assert np.allclose(force[~elastic], -fc * A, rtol=1e-9)
