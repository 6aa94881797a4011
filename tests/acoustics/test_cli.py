"""``python3 -m icefrac_acoustics synth``: files written, run.json honoured, errors clear."""
import gzip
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
    for name in ("pressure", "rms", "spectrum", "spectrogram"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10000
    assert "2 crack jumps" in capsys.readouterr().out
    # One hydrophone: the files of a one-channel record, no array in them.
    with np.load(out / "pressure.npz") as data:
        assert "hydrophones_xyz_m" not in data and data["p_pa"].ndim == 1


@pytest.mark.parametrize("channels", [1, 3])
def test_a_break_log_without_jumps_gives_a_silent_record_and_says_so(run_folder, channels,
                                                                      recwarn, caplog):
    write_breaks(run_folder / "breaks.csv", [])
    array = run_folder / "array.csv"
    array.write_text("x_m,y_m,z_m\n" + "31.75,15,5\n" * channels)
    out = run_folder / "silent"
    assert cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out),
                     *(["--array", str(array)] if channels > 1 else [])]) == 0
    with np.load(out / "pressure.npz") as data:
        assert data["p_pa"].size and not data["p_pa"].any()
    assert not [w for w in recwarn if "log-scaled" in str(w.message)]
    assert not [r for r in caplog.records if "legend" in r.getMessage()]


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


def test_a_breaks_file_that_is_not_there_is_named_before_anything_beside_it(tmp_path):
    """No hydrophone is given either: the missing file is what is said."""
    missing = tmp_path / "no-such-run" / "breaks.csv"
    with pytest.raises(SystemExit, match=f"No such file or directory: '{missing}'"):
        cli.main(["synth", str(missing), "--out", str(tmp_path / "o")])
    assert not (tmp_path / "o").exists()


def test_corrupt_breaks_file_names_the_line(run_folder):
    (run_folder / "breaks.csv").write_text(",".join(COLUMNS) + "\n0.1,1,2,3,abc,1,1,0,1,1e-4,1\n")
    with pytest.raises(SystemExit, match=r"breaks.csv:2: could not convert"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o")])


def test_a_crack_normal_that_is_not_unit_is_refused_naming_the_file(run_folder):
    rows = [ROWS[0], ROWS[1][:7] + (0.5, 0.5) + ROWS[1][9:]]
    write_breaks(run_folder / "breaks.csv", rows)
    with pytest.raises(SystemExit, match=r"breaks.csv: the crack normal \(nx, ny\) of row 2 "
                                         r"is not a unit vector"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  "--ice", "fluid"])
    assert not (run_folder / "o").exists()


@pytest.mark.parametrize("run, message", [
    ({"parameters": {"ice": "plastic"}}, "ice must be one of"),
    ({"ice_thickness_m": 40.0}, r"total_depth_m \(30.0 m\) must exceed ice_thickness_m"),
    ({"crack_path": {"whole_record": {"speed_m_s": -4.0}}}, "crack_speed_m_s must be positive"),
])
@pytest.mark.parametrize("command", ["synth", "locate"])
def test_a_run_json_whose_ice_or_crack_cannot_be_is_refused_by_name(run_folder, run, message,
                                                                     command):
    (run_folder / "run.json").write_text(json.dumps(dict(run, hydrophone_xyz_m=[31.75, 15, 5])))
    np.savez(run_folder / "pressure.npz", t_s=np.arange(100) / 8000, p_pa=np.zeros((4, 100)),
             fs_hz=np.float64(8000))
    target = run_folder / ("breaks.csv" if command == "synth" else "")
    with pytest.raises(SystemExit, match=f"{run_folder / 'run.json'}: .*{message}"):
        cli.main([command, str(target), "--out", str(run_folder / "o")])
    assert not (run_folder / "o").exists()


@pytest.mark.parametrize("late, options", [((1e9,), []), ((0.05,), ["--duration", "1e9"])],
                         ids=["a jump at 1e9 s", "--duration 1e9"])
def test_a_record_longer_than_the_memory_is_refused_before_it_is_made(run_folder, late,
                                                                       options):
    """A t_s in the wrong unit (ms, or iterations) makes a record of years."""
    write_breaks(run_folder / "breaks.csv", [ROWS[0], late + ROWS[1][1:]])
    with pytest.raises(SystemExit, match=r"the record would be 1e\+09 s at 20000 Hz on 1 "
                                         r"channel\(s\), needing about .* GiB, more than this "
                                         r"machine's .* GiB available"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  *options])
    assert not (run_folder / "o").exists()


def test_a_duration_that_ends_before_the_jumps_is_refused_in_the_options_words(run_folder):
    """The library's error tells a Python caller to pass duration_s=None; the
    command line's user is told about --duration and breaks.csv."""
    with pytest.raises(SystemExit, match=r"--duration 0.03 s ends before 1 of the 2 crack "
                                         r"jumps in .*breaks.csv \(the first at t = 0.05 s\): "
                                         r"lengthen --duration or leave it out"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  "--duration", "0.03"])
    assert not (run_folder / "o").exists()


@pytest.mark.parametrize("binary", [lambda text: bytes(range(256)) * 4, gzip.compress],
                         ids=["bytes", "gzip"])
def test_a_binary_breaks_file_is_refused_by_name(run_folder, binary):
    path = run_folder / "breaks.csv"
    path.write_bytes(binary(path.read_bytes()))
    with pytest.raises(SystemExit, match=r"breaks.csv: not a text file \(byte \d+ is not "
                                         r"utf-8\): expected a CSV table of crack jumps"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o")])
    assert not (run_folder / "o").exists()


def test_module_runs_as_a_program(run_folder):
    root = pathlib.Path(__file__).resolve().parents[2]
    env = dict(os.environ, PYTHONPATH=str(root))
    result = subprocess.run([sys.executable, "-m", "icefrac_acoustics", "synth",
                             str(run_folder / "breaks.csv"), "--out", str(run_folder / "m"),
                             "--model", "asymptotic"], capture_output=True, text=True,
                            env=env, cwd=run_folder)
    assert result.returncode == 0, result.stderr
    assert (run_folder / "m" / "pressure.wav").exists()


def test_array_csv_gives_a_multichannel_record_with_noise_and_a_clean_copy(run_folder):
    array = run_folder / "array.csv"
    array.write_text("x_m,y_m,z_m\n31.75,15,5\n-1.75,15,5\n15,31.75,6\n")
    out, clean = run_folder / "noisy", run_folder / "clean"
    assert cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--array",
                     str(array), "--duration", "0.5", "--fs", "8000", "--window", "0.1",
                     "--noise", "80", "--noise-spectrum",
                     "knudsen", "--noise-seed", "7", "--clean-out", str(clean)]) == 0
    with np.load(out / "pressure.npz") as data:
        p, xyz = data["p_pa"], data["hydrophones_xyz_m"]
        meta = json.loads(str(data["meta_json"]))
    with np.load(clean / "pressure.npz") as data:
        p_clean = data["p_pa"]
    assert p.shape == p_clean.shape == (3, 4000)
    assert xyz.tolist() == [[31.75, 15, 5], [-1.75, 15, 5], [15, 31.75, 6]]
    assert meta["noise"]["seed"] == 7 and meta["noise"]["spectrum"] == "knudsen"
    before = p_clean[:, :40]  # before the first arrival the clean record is silent
    assert not before.any() and np.all(np.std(p[:, :40], axis=1) > 0)
    assert np.abs(np.corrcoef(p - p_clean)[0, 1]) < 0.1
    wav_p, _ = read_wav_pa(out / "pressure.wav")
    assert wav_p.shape == (3, 4000)
    assert np.max(np.abs(wav_p - p)) < 1e-4 * np.abs(p).max()
    assert open(out / "rms.csv").readline().strip() == "t_s,rms_pa_0,rms_pa_1,rms_pa_2"
    assert np.loadtxt(out / "rms.csv", delimiter=",", skiprows=1).shape[1] == 4
    assert (out / "figures" / "spectrogram.png").stat().st_size > 20000


def test_synth_json_says_what_made_the_record(run_folder, tmp_path):
    array = tmp_path / "line.csv"
    array.write_text("x_m,y_m,z_m\n31.75,15,3\n25,15,12\n")
    out = run_folder / "line"
    cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--array",
              str(array), "--ice", "fluid", "--window", "0.1"])
    inputs = json.loads((out / "synth.json").read_text())["inputs"]
    assert inputs == {"breaks": str(run_folder / "breaks.csv"),
                      "run_json": str(run_folder / "run.json"),
                      "hydrophones_from": f"--array {array}", "ice_from": "--ice"}
    # Nothing beside the breaks: the stack and the ice are the defaults.
    alone = tmp_path / "alone"
    alone.mkdir()
    write_breaks(alone / "breaks.csv", ROWS)
    cli.main(["synth", str(alone / "breaks.csv"), "--out", str(alone / "o"), "--hydrophone",
              "25,15,10", "--window", "0.1"])
    inputs = json.loads((alone / "o" / "synth.json").read_text())["inputs"]
    assert inputs["run_json"] is None and inputs["hydrophones_from"] == "--hydrophone"
    assert inputs["ice_from"] == "the default (DEFAULT_ICE)"


def test_another_sites_seafloor_depth_is_heard_and_said(run_folder):
    """The paper's site is 30 m deep; a hydrophone 40 m down needs a deeper one."""
    out = run_folder / "deep"
    options = ["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--hydrophone",
               "25,15,40", "--window", "0.1", "--ice", "fluid"]
    with pytest.raises(SystemExit, match="receiver depth 40.0 m is not in the water"):
        cli.main(options)
    assert cli.main(options + ["--seafloor-depth", "50"]) == 0
    meta = json.loads((out / "synth.json").read_text())
    assert meta["medium"]["water"]["thickness_m"] == pytest.approx(50 - 1.75)
    with pytest.raises(SystemExit, match="--seafloor-depth.*must exceed ice_thickness_m"):
        cli.main(options + ["--seafloor-depth", "1.5"])


def test_tables_saved_by_a_spreadsheet_are_read(run_folder):
    """A spreadsheet's "CSV UTF-8" starts with a byte-order mark and ends lines in CRLF."""
    breaks = run_folder / "breaks.csv"
    breaks.write_bytes(b"\xef\xbb\xbf" + breaks.read_bytes().replace(b"\n", b"\r\n"))
    array = run_folder / "array.csv"
    array.write_bytes(b"\xef\xbb\xbfx_m,y_m,z_m\r\n31.75,15,5\r\n25,15,10\r\n")
    out = run_folder / "sheet"
    assert cli.main(["synth", str(breaks), "--out", str(out), "--array", str(array),
                     "--window", "0.1", "--ice", "fluid"]) == 0
    meta = json.loads((out / "synth.json").read_text())
    assert meta["events"] == 2 and meta["hydrophones_xyz_m"] == [[31.75, 15, 5], [25, 15, 10]]


@pytest.mark.parametrize("option", ["--fs", "--duration", "--window", "--seafloor-depth"])
@pytest.mark.parametrize("value", ["inf", "nan", "0", "-2"])
def test_a_length_or_rate_that_is_not_a_positive_number_is_refused_by_option(run_folder, option,
                                                                              value, capsys):
    with pytest.raises(SystemExit):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  option, value])
    assert f"argument {option}: must be a positive number, got '{value}'" in \
        capsys.readouterr().err
    assert not (run_folder / "o").exists()


def test_the_statistics_line_says_when_no_magnitude_could_be_had():
    """A catalogue whose jumps were all too faint to size has no Mc."""
    from icefrac_acoustics.gutenberg import statistics
    assert cli.statistics_line(statistics(np.array([np.nan]))) == "  no Mc: no events"
    line = cli.statistics_line(statistics(np.array([-2.0, -1.9, -2.1])))
    assert line.startswith("  Mc ") and "no b:" in line


def test_noise_that_cannot_be_drawn_writes_not_even_the_clean_copy(run_folder):
    with pytest.raises(SystemExit, match="AmbientNoise.level_db"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  "--noise", "1e308", "--clean-out", str(run_folder / "clean")])
    assert not (run_folder / "clean").exists() and not (run_folder / "o").exists()


def test_a_clean_copy_into_the_output_folder_itself_is_refused(run_folder):
    """It would be overwritten by the noisy record, and nothing would say so."""
    out = run_folder / "o"
    with pytest.raises(SystemExit, match="--clean-out .* is the --out folder"):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--noise", "80",
                  "--clean-out", str(run_folder / "." / "o")])
    assert not out.exists()


def test_repeated_hydrophone_option_makes_an_array(run_folder):
    out = run_folder / "two"
    cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--hydrophone",
              "31.75,15,5", "--hydrophone", "15,-1.75,5", "--fs", "8000", "--window", "0.1"])
    meta = json.loads((out / "synth.json").read_text())
    assert meta["hydrophones_xyz_m"] == [[31.75, 15.0, 5.0], [15.0, -1.75, 5.0]]


@pytest.mark.parametrize("content, message", [
    ("x_m,y_m\n1,2\n", "missing column.*z_m"),
    ("x_m,y_m,z_m\n1,2,abc\n", r"array.csv:2: could not convert"),
    ("x_m,y_m,z_m\n", "no hydrophones"),
    ("x_m,y_m,z_m\n31.75,15,5\n0,nan,5\n", r"array.csv:3: x_m,y_m,z_m must be finite, got "
                                           r"\[0.0, nan, 5.0\]"),
    ("x_m,y_m,z_m\n31.75,15,5\n0,15,40\n", "hydrophone 1: receiver depth 40.0 m is not in "
                                            "the water"),
    (gzip.compress(b"x_m,y_m,z_m\n31.75,15,5\n"), r"array.csv: not a text file \(byte \d+ is "
                                                  r"not utf-8\): expected a CSV table of "
                                                  r"hydrophones")],
    ids=["no z", "not a number", "no rows", "nan", "below the seafloor", "gzip"])
def test_bad_array_files_are_refused_naming_the_problem(run_folder, content, message):
    path = run_folder / "array.csv"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    with pytest.raises(SystemExit, match=message):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  "--array", str(run_folder / "array.csv")])


def test_hydrophone_and_array_together_are_refused(run_folder, capsys):
    (run_folder / "array.csv").write_text("x_m,y_m,z_m\n31.75,15,5\n")
    with pytest.raises(SystemExit):
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(run_folder / "o"),
                  "--hydrophone", "31.75,15,5", "--array", str(run_folder / "array.csv")])
    assert "--array: not allowed with argument --hydrophone" in capsys.readouterr().err
    assert not (run_folder / "o").exists()


def test_the_source_runs_at_the_floes_crack_speed(run_folder, capsys):
    """One crack speed: the floe's measured one from run.json, unless told otherwise."""
    def synth_speed(*extra):
        out = run_folder / "speed"
        cli.main(["synth", str(run_folder / "breaks.csv"), "--out", str(out), "--fs", "8000",
                  "--duration", "0.5", *extra])
        return json.loads((out / "synth.json").read_text())["source"]

    assert synth_speed() == {"crack_speed_m_s": 430.0, "roughening_amplitude": 0.5,
                             "roughening_frequency": 3,
                             "crack_speed_from": "field records (Xie 1994)"}
    run = json.loads((run_folder / "run.json").read_text())
    run["crack_path"] = {"whole_record": {"speed_m_s": 812.5}}
    (run_folder / "run.json").write_text(json.dumps(run))
    src = synth_speed()
    assert src["crack_speed_m_s"] == 812.5 and src["crack_speed_from"] == "floe's crack (run.json)"
    assert "crack speed 812 m/s" in capsys.readouterr().out
    assert synth_speed("--crack-speed", "600")["crack_speed_m_s"] == 600.0
