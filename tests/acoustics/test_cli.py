"""``python3 -m icefrac_acoustics synth``: files written, run.json honoured, errors clear."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from icefrac_acoustics import COLUMNS, cli
from icefrac_acoustics.wav import read_wav_pa


def write_breaks(path, rows):
    lines = [",".join(COLUMNS)]
    lines += [",".join(str(v) for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")


ROWS = [(0.01, 10, 1, 2, 20.0, 15.0, 1.1, 0.0, 1.0, 1.1e-4, 0.5),
        (0.05, 50, 3, 4, 22.0, 15.3, 0.9, 0.1, 0.995, 0.9e-4, 0.4)]


@pytest.fixture
def run_folder(tmp_path):
    write_breaks(tmp_path / "breaks.csv", ROWS)
    (tmp_path / "run.json").write_text(json.dumps({"hydrophone_xyz_m": [31.75, 15.0, 5.0],
                                                   "ice_thickness_m": 1.75}))
    return tmp_path


def test_synth_writes_every_output_using_the_run_json_hydrophone(run_folder, capsys):
    out = run_folder / "acoustics"
    assert cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out),
                     "--duration", "0.5"]) == 0
    with np.load(out / "pressure.npz") as data:
        p, t, fs = data["p_pa"], data["t_s"], float(data["fs_hz"])
        meta = json.loads(str(data["meta_json"]))
    assert fs == 20000.0 and p.size == 10000 and t[1] == pytest.approx(1 / fs)
    assert meta["hydrophone_xyz_m"] == [31.75, 15.0, 5.0] and meta["events"] == 2
    assert np.abs(p).max() > 1.0  # a 1 m jump 10 m off is loud, tens of pascals
    wav_p, wav_fs = read_wav_pa(out / "pressure.wav")
    assert wav_fs == fs
    assert np.max(np.abs(wav_p - p)) < 1e-4 * np.abs(p).max()  # 16 bits of the peak
    rms = np.loadtxt(out / "rms.csv", delimiter=",", skiprows=1)
    assert open(out / "rms.csv").readline().strip() == "t_s,rms_pa"
    assert rms.shape == (int(0.5 / 0.012), 2)
    for name in ("pressure", "rms", "spectrum"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10000
    assert "2 crack jumps" in capsys.readouterr().out


def test_command_line_hydrophone_overrides_run_json(run_folder):
    out = run_folder / "moved"
    cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--hydrophone",
              "25,15,10", "--fs", "8000", "--model", "two-layer"])
    meta = json.loads((out / "synth.json").read_text())
    assert meta["hydrophone_xyz_m"] == [25.0, 15.0, 10.0]
    assert meta["fs_hz"] == 8000.0 and meta["model"] == "two-layer"


def test_missing_hydrophone_is_a_clear_error(tmp_path):
    write_breaks(tmp_path / "breaks.csv", ROWS)
    with pytest.raises(SystemExit, match="no hydrophone position"):
        cli.main(["synth", str(tmp_path / "breaks.csv"), "--out", str(tmp_path / "o")])


def test_corrupt_breaks_file_names_the_line(run_folder):
    (run_folder / "breaks.csv").write_text(",".join(COLUMNS) + "\n0.1,1,2,3,abc,1,1,0,1,1e-4,1\n")
    with pytest.raises(SystemExit, match=r"breaks.csv:2: could not convert"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o")])


def test_module_runs_as_a_program(run_folder):
    root = pathlib.Path(__file__).resolve().parents[2]
    env = dict(os.environ, PYTHONPATH=str(root))
    result = subprocess.run([sys.executable, "-m", "icefrac_acoustics", "synth",
                             str(run_folder / "breaks.csv"), "--out", str(run_folder / "m"),
                             "--model", "asymptotic"], capture_output=True, text=True,
                            env=env, cwd=run_folder)
    assert result.returncode == 0, result.stderr
    assert (run_folder / "m" / "pressure.wav").exists()
