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
