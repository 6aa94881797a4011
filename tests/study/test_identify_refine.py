"""A refined identification end to end (``identify --refine``): rounds of finer grids on a
4 m floe, each running only its new points."""
import json
import re

import numpy as np
import pytest

from icefrac_study.observation import Setup
from icefrac_study.synthetic import make_observation

SMALL = Setup(size_m=4.0, notch_m=4.0 / 3, thickness_m=1.75, hydrophones_xyz_m=((5.75, 2.0, 5.0),),
              cod_rate_m_s=1e-2, duration_s=0.25, fs_hz=8000.0, ice="fluid")


def test_a_refined_identification_runs_finer_grids_and_never_a_run_twice(tmp_path, identify_cli):
    observation = make_observation(tmp_path / "floe4m", SMALL, 4.4e5, 0.22, seed=11)
    out = tmp_path / "out"
    status, printed = identify_cli(observation, "--out", out, "--vary", "strength=3e5:5e5:2",
                                   "--vary", "lmin=0.18:0.26:2", "--seeds", "2", "--refine", "1",
                                   "--workers", "2")
    assert status == 0, printed[-3000:]
    result = json.loads((out / "identified.json").read_text())
    rounds = result["rounds"]
    # one round asked for, one more allowed while the answer is on an edge
    assert 2 <= len(rounds) <= 3
    assert rounds[0]["grid"] == {"strength_pa": [3e5, 5e5], "lmin_m": [0.18, 0.26]}
    studies = re.findall(r"(\d+) rows, (\d+) complete already, (\d+) to run", printed)
    assert len(studies) == len(rounds)
    for before, now, study in zip(rounds, rounds[1:], studies[1:]):
        steps = {k: np.diff(v)[0] for k, v in now["grid"].items()}
        assert steps == pytest.approx({k: np.diff(v)[0] / 2 for k, v in before["grid"].items()})
        # a round runs only its new points: every run of the rounds before is reused
        assert study == (str(now["runs_total"]), str(before["runs_total"]), str(now["runs_new"]))
        assert now["runs_new"] < 2 * len(now["grid"]["strength_pa"]) * len(now["grid"]["lmin_m"])
    assert result["settled_round"] in range(len(rounds)) or result["settled_round"] is None
    assert (result["settled_round"] is None) == bool(result["at_edge"])
    for name in result["at_edge"]:
        assert f"the best fit of {name}" in printed
