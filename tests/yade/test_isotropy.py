"""No mesh bias: the random material is as strong along any direction, and
cracks across its pull.

Jirásek and Bažant found cracks in a square lattice following its mesh lines
and diagonals whatever the load; a random packing must not.  Squares of 15 m
cut from packings turned by 0, 30, 45 and 60° are pulled along x in YADE
(yade_pull.py), eight seeds each.  A mesh-biased material would be weaker
along some directions and tilt its cracks toward its mesh lines (by 15-45° at
these angles).
"""
import json
import os

import numpy as np
import pytest

from conftest import HERE, run_yade

ANGLES = (0, 30, 45, 60)
SEEDS = tuple(range(1, 9))


@pytest.fixture(scope="module")
def pulls(tmp_path_factory):
    d = tmp_path_factory.mktemp("pull")
    run_yade(os.path.join(HERE, "yade_pull.py"), d / "pull.json", "rsa",
             ",".join(map(str, SEEDS)), ",".join(map(str, ANGLES)), cwd=d, timeout=600)
    return json.loads((d / "pull.json").read_text())["pulls"]


def crack_axis(mid):
    """Unit direction of a crack from its broken links' midpoints (principal axis),
    pointing to +y."""
    m = np.asarray(mid) - np.mean(mid, axis=0)
    d = np.linalg.eigh(m.T @ m)[1][:, 1]
    return d if d[1] >= 0 else -d


def test_tensile_strength_does_not_depend_on_the_direction(pulls):
    means = {a: np.mean([p["strength_pa"] for p in pulls[str(a)]]) for a in ANGLES}
    overall = np.mean(list(means.values()))
    for a, m in means.items():
        assert m == pytest.approx(overall, rel=0.05), (a, m, overall)
    assert 0.1e6 < overall < 0.4e6        # below the links' own 0.4 MPa, as a network's is


def test_cracks_run_across_the_pull(pulls):
    """The mean crack direction of each pull angle (the principal axis of the
    seeds' axes) is within 20° of the direction normal to the pull, and every
    square did separate (the force fell below a fifth of its peak)."""
    for a in ANGLES:
        axes = np.array([crack_axis(p["broken_mid"]) for p in pulls[str(a)]])
        mean = np.linalg.eigh(axes.T @ axes)[1][:, 1]
        tilt = np.degrees(np.arccos(abs(mean[1])))
        assert tilt < 20.0, (a, tilt)
        assert all(p["final_fraction"] < 0.2 for p in pulls[str(a)])
