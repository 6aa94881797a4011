"""The stable step from the power iteration is YADE's real limit."""
import json
import os

import numpy as np
import pytest

from conftest import HERE, run_yade


def test_leapfrog_is_stable_below_and_unstable_above_the_limit(tmp_path):
    out = tmp_path / "dt.json"
    run_yade(os.path.join(HERE, "yade_timestep.py"), out, cwd=tmp_path)
    r = json.loads(out.read_text())
    # below the limit the tiny random motion stays tiny ...
    assert r["growth"]["0.95"] < 10
    # ... 5 % above it the highest mode grows without bound
    assert r["growth"]["1.05"] > 1e6
    # and the limit is of the order of the paper's 0.3 ms
    assert 0.2e-3 < r["dt_limit"] < 0.4e-3


def cundall_oscillator(factor, damping, steps=3000):
    """|x| growth of one oscillator (ω = 1) stepped by YADE's leap-frog with its
    second-order local damping, at ``factor`` x 2/(ω √(1 + damping))."""
    h = factor * 2.0 / np.sqrt(1.0 + damping)
    x, v = 1e-6, 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(steps):
            a = -x
            a *= 1.0 - damping * np.sign(a * (v + 0.5 * h * a))   # NewtonIntegrator's rule
            v += h * a
            x += h * v
    return abs(x) / 1e-6


@pytest.mark.parametrize("damping", [0.2, 0.6])
def test_local_damping_lowers_the_stable_step(damping):
    """With YADE's local damping λ the limit is 2/(ω √(1 + λ)), not 2/ω.

    The rule multiplies an acceleration that opposes the motion by 1 + λ, so
    the oscillator sees a stiffness up to (1 + λ) ω².  Just below the limit it
    comes to rest; 1 % above it, still below 2/ω, it blows up.  (Further above,
    the sign switching can also happen to settle: the growth is not monotone
    in the step, so the limit is a bound, not an edge the runs may approach;
    they use 0.9 of it.)
    """
    assert cundall_oscillator(0.95, damping) < 1e-3
    assert cundall_oscillator(0.99, damping) < 1e-3
    assert not cundall_oscillator(1.01, damping) < 1e6


def test_the_damped_lattice_is_stable_below_its_limit(tmp_path):
    """The 15 m lattice with local damping 0.2 at 0.95 of its damped limit: the
    tiny random motion dies away."""
    out = tmp_path / "dt.json"
    run_yade(os.path.join(HERE, "yade_timestep.py"), out, 0.2, cwd=tmp_path)
    r = json.loads(out.read_text())
    assert r["dt_limit"] * 1.05 < 2 / r["omega_max"]
    assert r["growth"]["0.95"] < 1
