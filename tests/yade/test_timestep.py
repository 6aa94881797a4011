"""The stable step from the power iteration is YADE's real limit."""
import json
import os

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


def test_local_damping_lowers_the_stable_step(tmp_path):
    """With YADE's local damping λ the limit is 2/(ω_max √(1 + λ)), not 2/ω_max.

    At the default λ = 0.2, 5 % above the damped limit (still 4 % below the
    undamped 2/ω_max) the highest mode grows without bound; 5 % below it the
    motion dies away.  A step of dt_safety x 2/ω_max would blow up for any
    λ above about 0.23 (at λ = 0.8 the 30 m floe's links broke all over the
    floe within 150 steps), so the runs use the damped limit.
    """
    out = tmp_path / "dt.json"
    run_yade(os.path.join(HERE, "yade_timestep.py"), out, 0.2, cwd=tmp_path)
    r = json.loads(out.read_text())
    assert r["dt_limit"] * 1.05 < 2 / r["omega_max"]
    assert r["growth"]["0.95"] < 1
    assert r["growth"]["1.05"] > 1e6
