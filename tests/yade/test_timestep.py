"""The stable step from the power iteration is YADE's real limit."""
import json
import os

import numpy as np
import pytest

from conftest import HERE, run_yade
from icefloe import lattice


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
    second-order local damping, at ``factor`` x the step the runs take as stable."""
    h = factor * lattice.stable_time_step(1.0, damping)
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


def dashpot_oscillator(factor, viscous_time, steps=3000):
    """|x| growth of one oscillator (ω = 1) with a dashpot c = ω² τ acting on the
    half-step velocity before the step, as YADE's viscous law does, at
    ``factor`` x the step the runs take as stable."""
    h = factor * lattice.stable_time_step(1.0, 0.0, viscous_time)
    x, v = 1e-6, 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(steps):
            v += h * (-x - viscous_time * v)
            x += h * v
    return abs(x) / 1e-6


@pytest.mark.parametrize("viscous_time", [0.2, 1.0])
def test_viscous_links_lower_the_stable_step(viscous_time):
    """With ξ = ωτ/2 the limit is (2/ω)(√(1 + ξ²) − ξ): the oscillator rings
    down just below it and blows up just above it."""
    assert dashpot_oscillator(0.99, viscous_time) < 1e-2
    assert not dashpot_oscillator(1.01, viscous_time) < 1e6


def test_the_damped_lattice_is_stable_below_its_limit(tmp_path):
    """The 15 m lattice with the default local damping, 0.6, at 0.95 of its
    damped limit: the tiny random motion dies away."""
    out = tmp_path / "dt.json"
    run_yade(os.path.join(HERE, "yade_timestep.py"), out, 0.6, cwd=tmp_path)
    r = json.loads(out.read_text())
    assert r["dt_limit"] * 1.05 < 2 / r["omega_max"]
    assert r["growth"]["0.95"] < 1
