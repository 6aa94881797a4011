"""Identification end to end: a synthetic observation at known values recovered from the
records of a small grid run on two local Dask workers; bad input refused before any run.

The case: an 8 m floe (notch 8/3 m), a COD ramp of 10 mm/s, half a second of record at
10 kHz on two hydrophones in ambient noise of 70 dB re 1 µPa²/Hz, made at ft = 0.42 MPa
and lmin = 0.32 m with a seed of its own (7), radiating at its own crack speed; the grid:
ft 0.3, 0.4, 0.5 MPa × lmin 0.25, 0.4 m × 3 seeds (18 floe runs). The strength sets when
the floe breaks (every time scales with ft), so it is asked to come out within 20 % of the
truth; one small floe, three seeds and two spacings pin the spacing only loosely, so of
lmin and of what follows from it the 95 % intervals are asked to hold the truth.
"""
import csv
import json
import shutil

import numpy as np
import pytest

from icefrac_study.features import NAMES, transform
from icefrac_study.identify import Simulations
from icefrac_study.misfit import MIN_SCATTER
from icefrac_study.observation import Setup
from icefrac_study.simulate import Hearing, Run
from icefrac_study.synthetic import TRUTH_FILE, make_observation

SETUP = Setup(size_m=8.0, notch_m=8.0 / 3, thickness_m=1.75,
              hydrophones_xyz_m=((9.75, 4.0, 5.0), (4.0, 9.75, 5.0)), cod_rate_m_s=1e-2,
              duration_s=0.5, fs_hz=10000.0, ice="fluid")   # the plumbing, at the paper's cost
TRUTH = {"strength_pa": 4.2e5, "lmin_m": 0.32}
GRID = ["--vary", "strength=3e5:5e5:3", "--vary", "lmin=0.25:0.4:2", "--seeds", "3"]


@pytest.fixture(scope="module")
def identified(tmp_path_factory, identify_cli):
    if shutil.which("yade") is None:
        pytest.fail("yade is not installed: run ./install.sh")
    tmp = tmp_path_factory.mktemp("identify")
    observation = make_observation(tmp / "floe8m", SETUP, TRUTH["strength_pa"],
                                   TRUTH["lmin_m"], seed=7, noise_db=70.0)
    out = tmp / "out"
    status, printed = identify_cli(observation, "--out", out, *GRID, "--workers", "2",
                               "--truth", "strength=4.2e5,lmin=0.32")
    assert status == 0, printed[-3000:]
    result = json.loads((out / "identified.json").read_text())
    truth = json.loads((observation / TRUTH_FILE).read_text())
    return tmp, observation, out, result, truth, printed


def test_the_truth_is_recovered_within_the_stated_bounds(identified):
    _, _, _, result, truth, _ = identified
    for key in ("strength_pa", "lmin_m", "micro_fracture_energy_j_m2", "mean_spacing_m",
                "mean_link_length_m"):
        assert {key, f"{key}_lo", f"{key}_hi", f"{key}_lo95", f"{key}_hi95"} <= set(result), key
        assert result[f"{key}_lo95"] <= result[f"{key}_lo"] <= result[key] <= result[f"{key}_hi"] \
            <= result[f"{key}_hi95"], key
    assert abs(result["strength_pa"] / truth["strength_pa"] - 1) < 0.2
    for key in ("strength_pa", "lmin_m", "micro_fracture_energy_j_m2", "mean_spacing_m"):
        assert result[f"{key}_lo95"] <= truth[key] <= result[f"{key}_hi95"], key
    assert result["truth"] == TRUTH
    # the record's own crack speed, which no simulation was told, is found
    seen = result["observations"][0]
    assert seen["crack_speed_m_s_lo95"] <= truth["crack_speed_m_s"] <= seen["crack_speed_m_s_hi95"]
    # the noise, measured from the record, went into every simulated record
    assert seen["noise_level_db"] == pytest.approx(70.0, abs=2.0)
    assert result["rounds"][0]["grid"] == {"strength_pa": [3e5, 4e5, 5e5], "lmin_m": [0.25, 0.4]}
    assert result["at_edge"] == [n for n in ("strength", "lmin") if n in result["at_edge"]]


def test_misfit_csv_holds_every_run_with_its_features_and_misfits(identified):
    _, _, out, result, _, _ = identified
    with open(out / "misfit.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 3 * 2 * 3 and {r["status"] for r in rows} == {"complete"}
    assert len({r["crack_speed_m_s"] for r in rows}) == 1
    points = {}
    for row in rows:
        points.setdefault((row["strength_pa"], row["lmin_m"]), []).append(row)
        assert float(row["onset_s"]) < float(row["t50_s"]) < 0.5
        assert float(row["centroid_hz"]) > 0 and float(row["misfit"]) >= 0
    assert len(points) == 6
    for runs in points.values():
        assert sorted(int(r["seed"]) for r in runs) == [1, 2, 3]
        assert len({r["point_misfit"] for r in runs}) == 1
    # the misfits are what the features say: recomputed from the file itself, to
    # what its six significant digits allow (a scatter taken at a speed between
    # two of those heard was 1e-3 off)
    observed = {n: transform(n, v) for n, v in result["observations"][0]["features"].items()}
    values = np.array([[transform(n, float(r[n])) for n in NAMES] for r in rows])
    keys = [(r["strength_pa"], r["lmin_m"]) for r in rows]
    means = {k: values[[i for i, q in enumerate(keys) if q == k]].mean(axis=0) for k in points}
    deviation = values - np.array([means[k] for k in keys])
    variance = np.sum(deviation ** 2, axis=0) / (len(rows) - len(points)) + MIN_SCATTER ** 2
    y = np.array([observed[n] for n in NAMES])
    for i, row in enumerate(rows):
        point = np.sum((y - means[keys[i]]) ** 2 / variance) / (1 + 1 / 3)
        assert float(row["point_misfit"]) == pytest.approx(point, rel=1e-4)
        run = np.sum((y - values[i]) ** 2 / (2 * variance))
        assert float(row["misfit"]) == pytest.approx(run, rel=1e-4)


def test_the_figure_progress_and_cost_are_written(identified):
    _, _, out, result, _, printed = identified
    assert (out / "figures" / "misfit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "18/18 rows done" in printed and "identified: ft = " in printed
    cost = result["cost"]
    assert cost["runs"] == 18 and cost["yade_s"] > 0 and cost["synthesis_s"] > 0
    # each of the two workers makes the field once, every other record reuses it
    assert cost["transfer_functions_reused"] >= 16
    assert sum(cost[k] for k in cost if k.endswith("_share")) == pytest.approx(1.0)


def test_resume_keeps_every_run_and_gives_the_same_result(identified, identify_cli):
    _, observation, out, result, _, _ = identified
    status, printed = identify_cli(observation, "--out", out, *GRID)
    assert status != 0 and "pass --resume to keep them" in printed + str(status)
    status, printed = identify_cli(observation, "--out", out, *GRID, "--resume")
    assert status == 0, printed[-2000:]
    assert "18 complete already, 0 to run" in printed
    again = json.loads((out / "identified.json").read_text())
    for key in ("strength_pa", "strength_pa_lo", "lmin_m", "lmin_m_hi95"):
        # the same runs and features; multithreaded BLAS may sum in another order
        assert again[key] == pytest.approx(result[key], rel=1e-9)


def test_missing_points_are_those_without_a_complete_run():
    hearing = Hearing(SETUP, speeds_m_s=(430.0,))
    runs = [Run("4m-x", s, m, k) for s in (3e5, 5e5) for m in (0.2, 0.25) for k in (1, 2)]
    record = {hearing.key(): {"channels": [{n: [1.0] for n in NAMES}], "model": {},
                              "jumps": 3}}
    results = {r.description: record for r in runs}
    results[runs[0].description] = None          # one seed of (3e5, 0.2) failed: still run
    results[runs[6].description] = results[runs[7].description] = None   # (5e5, 0.25): none
    simulations = Simulations(runs, results, 2, {"obs": hearing}, {"obs": "4m-x"})
    assert simulations.missing() == [(5e5, 0.25)]


def test_runs_that_did_not_crack_within_the_record_are_left_out_and_named():
    hearing = Hearing(SETUP, speeds_m_s=(430.0,))
    runs = [Run("4m-x", s, m, k) for s in (3e5, 5e5) for m in (0.2, 0.25) for k in (1, 2)]
    cracked = {hearing.key(): {"channels": [{n: [2.0] for n in NAMES}], "model": {},
                               "jumps": 3}}
    # a floe that has not cracked by the record's end: the floors of a silent record
    floors = {n: [1e-6] for n in NAMES}
    quiet = {hearing.key(): {"channels": [floors], "model": {}, "jumps": 0}}
    results = {r.description: cracked for r in runs}
    results[runs[7].description] = quiet        # seed 2 of (5e5, 0.25)
    simulations = Simulations(runs, results, 2, {"obs": hearing}, {"obs": "4m-x"})
    samples = simulations.samples("obs")
    assert np.isnan(samples[3, 1]).all() and np.isfinite(samples[3, 0]).all()
    assert np.isfinite(samples[:3]).all()
    assert simulations.silent() == [runs[7].description]
    assert simulations.missing() == []          # a silent run ran: nothing to run again
    assert np.isfinite(simulations.samples("obs", silent=True)).all()


@pytest.mark.parametrize("argv, message", [
    (["--vary", "strength=3e5:5e5:3"], "--vary lmin=LO:HI:N missing"),
    (["--vary", "strength=3e5:5e5:1", "--vary", "lmin=0.2:0.3:2"], "N must be at least 2"),
    (["--vary", "strength=5e5:3e5:3", "--vary", "lmin=0.2:0.3:2"], "need 0 < LO < HI"),
    (["--vary", "young=1e9:5e9:3", "--vary", "lmin=0.2:0.3:2"], "'young' is not identified"),
    (["--vary", "strength=4e5", "--vary", "lmin=0.3"], "nothing to identify"),
    (GRID[:4] + ["--seeds", "1"], "seeds must be at least 2"),
    (GRID + ["--truth", "strength=4e5"], "give both strength and lmin"),
    (["--vary", "strength=3e5:5e5:3", "--vary", "lmin=0.3", "--refine", "1"],
     "lmin has the single value 0.3 m"),
    (GRID + ["--noise-level", "nan"], "--noise-level must be a finite number"),
    (["--vary", "strength=3e5:5e5:3", "--vary", "lmin=0.6:1.0:3"],
     "--vary lmin: the floe model refuses the grid point strength = 300000 Pa, lmin = 1 m"),
])
def test_bad_arguments_are_refused_before_any_run(tmp_path, identify_cli, argv, message):
    folder = tmp_path / "obs"
    folder.mkdir()
    (folder / "observation.json").write_text(json.dumps({k: v for k, v in SETUP.as_dict().items()
                                                         if k != "fs_hz"
                                                         and k != "ice_density_kg_m3"}))
    np.savez(folder / "pressure.npz", t_s=np.arange(5000) / 1e4,
             p_pa=np.random.default_rng(1).normal(0, 1, (2, 5000)), fs_hz=np.float64(1e4),
             hydrophones_xyz_m=np.array(SETUP.hydrophones_xyz_m))
    status, printed = identify_cli(folder, "--out", tmp_path / "out", *argv)
    assert message in str(status)
    if "refuses the grid point" in message:
        assert "it allows lmin < 0.9 m" in str(status)
    assert not (tmp_path / "out").exists()


def test_a_bad_observation_is_refused_by_name_before_any_run(tmp_path, identify_cli):
    folder = tmp_path / "obs"
    folder.mkdir()
    (folder / "observation.json").write_text(json.dumps({"size_m": 8.0}))
    np.savez(folder / "pressure.npz", t_s=np.arange(10) / 1e4, p_pa=np.zeros(10),
             fs_hz=np.float64(1e4))
    status, _ = identify_cli(folder, "--out", tmp_path / "out", *GRID)
    assert "observation.json: missing key(s) notch_m, thickness_m" in str(status)
    assert not (tmp_path / "out").exists()


def test_a_record_without_a_crack_jump_is_refused_before_any_run(tmp_path, identify_cli):
    from icefrac_study.observation import write_observation
    rng = np.random.default_rng(3)
    quiet = rng.normal(0.0, 0.05, (2, SETUP.samples))     # ambient noise and nothing else
    write_observation(tmp_path / "obs", SETUP, quiet)
    status, _ = identify_cli(tmp_path / "obs", "--out", tmp_path / "out", *GRID)
    assert "no crack jump is picked in the record" in str(status)
    assert not (tmp_path / "out").exists()
