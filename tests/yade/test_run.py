"""Short notched runs end to end: outputs, servo tracking, crack path, determinism.

The floe is small (12 m, particles at 0.5-1.0 m, 0.8 s of record) so the runs
take seconds.  Link strengths are uniform here (strength_cov 0), so no weak link
lies off the line; the random packing itself is not symmetric about y = L/2
(test_symmetry.py checks the code on a mirrored one).
"""
import json
import os
import re

import numpy as np
import pytest

from conftest import ROOT, run_yade
from icefrac_acoustics.events import COLUMNS, DIRECTION_COLUMNS, read_breaks
from icefrac_acoustics.floerun import read_run_json
from icefrac_acoustics.medium import medium_for_run
from icefrac_acoustics.output import read_record
from icefrac_acoustics.source import source_for_run
from icefrac_acoustics.synthesis import Record, synthesize
from icefloe import sound

ARGS = ["--size", "12", "--lmin", "0.5", "--lmax", "1.0", "--duration", "0.8",
        "--cod-rate", "5e-3", "--strength-cov", "0", "--no-acoustics", "--progress-every", "0.2",
        "--vtk", "0.25"]
SCRIPT = os.path.join(ROOT, "yade_scripts", "floe.py")


def _run(tmp_path_factory, name, *extra):
    d = tmp_path_factory.mktemp(name)
    p = run_yade(SCRIPT, *ARGS, "--out", d / "out", *extra, cwd=d)
    return d / "out", p.stdout


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return _run(tmp_path_factory, "run")


def _history(out):
    data = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    return {n: data[n] for n in data.dtype.names}


def test_outputs_and_run_record(run):
    out, stdout = run
    for name in ("breaks.csv", "history.csv", "run.json", "figures/particle_system.png",
                 "figures/broken_links.png", "figures/load_cod.png"):
        assert (out / name).is_file(), name
    rec = json.loads((out / "run.json").read_text())
    assert rec["status"] == "complete"
    assert rec["hydrophone_xyz_m"] == [13.75, 6.0, 5.0]
    assert rec["ice_thickness_m"] == 1.75 and rec["seed"] == 1
    assert rec["parameters"]["lmin"] == 0.5
    assert rec["versions"]["yade"].startswith("2023")
    # the kernels the time step's last bits follow (Debian's numpy and scipy run OpenBLAS)
    assert rec["versions"]["blas"].startswith("OpenBLAS ")
    assert rec["model"]["particles"] > 0 and rec["model"]["links"] > 0
    assert rec["model"]["dt_s"] < rec["model"]["dt_stable_s"]
    assert {"model_s", "scene_s", "simulate_s", "figures_s", "run_s"} <= set(rec["stages_s"])
    assert rec["stages_s"]["run_s"] >= rec["stages_s"]["simulate_s"]
    assert rec["host"] and rec["started_utc"] <= rec["finished_utc"]
    assert rec["peak_memory_mib"] > 10
    assert rec["acoustics"]["status"] == "skipped"
    header = (out / "breaks.csv").read_text().splitlines()[0]
    assert header == ",".join(COLUMNS + DIRECTION_COLUMNS)
    h = _history(out)
    assert set(h) >= {"t_s", "jack_force_n", "cod_m", "cmod_m", "broken_links"}
    # progress lines: simulated time, breaks so far, time left
    assert "ETA" in stdout and "breaks" in stdout


def test_cod_follows_the_ramp_before_the_peak(run):
    out, _ = run
    h = _history(out)
    peak = int(np.argmax(h["jack_force_n"]))
    t_peak = h["t_s"][peak]
    assert 0.1 < t_peak < 0.7                       # the run reached and passed its peak
    window = (h["t_s"] > 0.1 * t_peak) & (h["t_s"] <= t_peak)
    err = np.abs(h["cod_m"][window] - h["cod_target_m"][window]) / h["cod_target_m"][window]
    assert err.max() < 0.05


def test_breaks_start_at_the_tip_and_run_along_the_symmetry_line(run):
    out, _ = run
    rec = json.loads((out / "run.json").read_text())
    L, a0 = rec["floe_size_m"], rec["notch_m"]
    b = read_breaks(out / "breaks.csv")
    assert len(b["t_s"]) >= 10
    assert np.all(np.diff(b["t_s"]) >= 0)
    # the first crack jumps are at the tip
    first = np.hypot(b["x_m"][:3] - a0, b["y_m"][:3] - L / 2)
    assert np.all(first < 1.0)
    # all of them ahead of the tip, close to the line, and the crack advances
    assert np.all(b["x_m"] > a0 - 0.5)
    assert np.all(np.abs(b["y_m"] - L / 2) < L / 8)
    assert b["x_m"].max() > a0 + 0.5 * (L - a0)
    # each jump crosses its link, pointing away from the tip
    t = np.column_stack([b["tx"], b["ty"]])
    n = np.column_stack([b["nx"], b["ny"]])
    assert np.allclose(np.einsum("ij,ij->i", t, n), 0, atol=1e-9)
    assert np.all((b["x_m"] - a0) * b["tx"] + (b["y_m"] - L / 2) * b["ty"] >= 0)
    # the logged energy is the links' triangle area: positive, tens of joules
    assert np.all(b["energy_j"] > 0) and np.all(b["opening_m"] > 0)


def test_energy_balances(run):
    """Jack work = elastic + kinetic + link dissipation + damping, each term on its own."""
    out, _ = run
    e = json.loads((out / "run.json").read_text())["energy"]
    b = read_breaks(out / "breaks.csv")
    assert e["dissipated_broken_j"] == pytest.approx(b["energy_j"].sum())
    for name in ("jack_work_j", "elastic_j", "kinetic_j", "dissipated_by_links_j", "damping_j"):
        assert e[name] >= 0, name
    assert e["dissipated_broken_j"] > 0.1 * e["jack_work_j"]
    assert e["relative_imbalance"] < 0.05


def test_crack_path_record(run):
    out, _ = run
    rec = json.loads((out / "run.json").read_text())
    b = read_breaks(out / "breaks.csv")
    whole = rec["crack_path"]["whole_record"]
    assert whole["breaks"] == len(b["t_s"]) and whole["band_m"] == pytest.approx(1.2)
    assert whole["fraction_in_band"] == pytest.approx(np.mean(np.abs(b["y_m"] - 6.0) <= 1.2))
    half = rec["crack_path"]["to_half_post_peak"]
    assert half["t_end_s"] == rec["results"]["half_post_peak_time_s"]
    assert half["breaks"] == int(np.sum(b["t_s"] <= half["t_end_s"]))


def test_vtk_frames_show_the_broken_links(run):
    """Frames every 0.25 s, listed with their times; each marks the links broken by then."""
    out, _ = run
    rec = json.loads((out / "run.json").read_text())
    b = read_breaks(out / "breaks.csv")
    pvd = (out / "vtk" / "frames.pvd").read_text()
    times = [float(v) for v in re.findall(r'timestep="([^"]+)"', pvd)]
    assert len(times) == 4 and np.allclose(np.diff(times), 0.25, atol=2e-3)
    text = (out / "vtk" / "frame_00003.vtk").read_text().split("\n")
    n = int(next(line for line in text if line.startswith("POINTS")).split()[1])
    assert n == rec["model"]["particles"]
    k = text.index("SCALARS broken int 1") + 2
    broken = np.array(text[k:k + rec["model"]["links"]], dtype=int)
    assert broken.sum() == int(np.sum(b["t_s"] <= times[3]))


def test_viscous_links_break_with_their_dashpots(run, tmp_path_factory):
    """The paper's viscous link stress (clumps of a CPM and a dashpot sphere):
    the crack still runs, the step shrinks by the viscous rule, and erasing a
    broken link's dashpot is not taken for another break (no extra scan)."""
    out, _ = _run(tmp_path_factory, "viscous", "--damping", "0", "--viscous-time", "8e-5")
    rec = json.loads((out / "run.json").read_text())
    plain = json.loads((run[0] / "run.json").read_text())
    b = read_breaks(out / "breaks.csv")
    assert rec["status"] == "complete" and len(b["t_s"]) >= 10
    assert rec["results"]["break_scans"] == len(np.unique(b["iter"]))
    assert rec["damping"]["viscous_ratio_highest_mode"] > 0.05
    assert rec["model"]["dt_stable_s"] < rec["model"]["dt_stable_undamped_s"]
    assert rec["model"]["omega_max_rad_s"] == pytest.approx(plain["model"]["omega_max_rad_s"])
    assert "not_counted" in rec["energy"]


def test_same_seed_same_breaks_and_a_record_of_the_whole_test(run, tmp_path_factory):
    """The repeat also makes the record: from t = 0 to the end of the test,
    and every jump's window whole (what the acoustics make alone, in its
    first samples, then silence)."""
    out, _ = run
    d = tmp_path_factory.mktemp("again")
    args = [a for a in ARGS if a != "--no-acoustics"]
    run_yade(SCRIPT, *args, "--out", d / "out", cwd=d)
    again = d / "out"
    assert (again / "breaks.csv").read_bytes() == (out / "breaks.csv").read_bytes()
    info = read_run_json(again / "run.json", complete=True)
    assert info["acoustics"]["status"] == "done"
    for name in ("pressure.npz", "pressure.wav", "rms.csv", "synth.json"):
        assert (again / name).is_file(), name
    record = read_record(again)
    breaks = read_breaks(again / "breaks.csv")
    alone = synthesize(breaks, medium_for_run(info), info["hydrophone_xyz_m"],
                       source=source_for_run(info)[0], progress=False)
    duration = info["parameters"]["duration"]
    assert alone.t_s.size < round(duration * record.fs_hz)   # the last window ends before
    assert record.t_s.size == round(duration * record.fs_hz)
    assert record.t_s.size / record.fs_hz == info["acoustics"]["record_s"]
    n = alone.t_s.size
    # equal up to the FFTs' round-off (their plans may differ with alignment)
    assert np.max(np.abs(record.p_pa[:n] - alone.p_pa)) <= 1e-9 * np.max(np.abs(alone.p_pa))
    assert not record.p_pa[n:].any()


def test_a_study_run_without_energy_tracker_or_figures_breaks_the_same(run, tmp_path_factory):
    """The identification's runs: no energy balance, no figures, the same crack."""
    out, _ = run
    d = tmp_path_factory.mktemp("no_energy")
    run_yade(SCRIPT, *ARGS, "--no-energy", "--no-figures", "--out", d / "out", cwd=d)
    assert (d / "out" / "breaks.csv").read_bytes() == (out / "breaks.csv").read_bytes()
    assert (d / "out" / "history.csv").read_bytes() == (out / "history.csv").read_bytes()
    info = read_run_json(d / "out" / "run.json", complete=True)
    e = info["energy"]
    assert e["damping_j"] is e["sum_of_terms_j"] is e["relative_imbalance"] is None
    assert "--no-energy" in e["not_computed"] and e["jack_work_j"] > 0
    assert info["parameters"]["figures"] is False and "figures_s" not in info["stages_s"]
    assert not (d / "out" / "figures").exists()


def test_yade_batch_table(tmp_path):
    """yade-batch feeds table columns named like FloeSpec fields to the script."""
    import subprocess
    table = tmp_path / "table.txt"
    table.write_text("description seed size lmin lmax duration out acoustics\n"
                     f"a 3 12.0 0.5 1.0 0.02 '{tmp_path / 'a'}' False\n"
                     f"b 4 12.0 0.5 1.0 0.02 '{tmp_path / 'b'}' False\n")
    p = subprocess.run(["yade-batch", "-j", "2", "--log", "@.log",
                        str(table), SCRIPT], capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    seeds = [json.loads((tmp_path / r / "run.json").read_text())["seed"] for r in "ab"]
    assert seeds == [3, 4]


def test_a_record_is_lengthened_to_the_test_and_never_cut():
    record = Record(t_s=np.arange(5) / 10.0, p_pa=np.arange(1.0, 6.0), fs_hz=10.0,
                    meta={"duration_s": 0.5})
    longer = sound.whole_test(record, 0.8)
    assert longer.t_s.tolist() == (np.arange(8) / 10.0).tolist()
    assert longer.p_pa.tolist() == [1, 2, 3, 4, 5, 0, 0, 0] and longer.meta["duration_s"] == 0.8
    assert sound.whole_test(record, 0.3) is record   # the last windows' tails are kept
    channels = Record(t_s=record.t_s, p_pa=np.ones((2, 5)), fs_hz=10.0)
    assert sound.whole_test(channels, 0.7).p_pa.shape == (2, 7)
