"""A floe run's folder read through its one reader: run.json, history.csv, completion."""
import json

import pytest

from icefrac_acoustics.floerun import (HISTORY_COLUMNS, completion, read_history, read_run,
                                       read_run_json)


def write_json(path, value):
    path.write_text(json.dumps(value))
    return path


@pytest.mark.parametrize("text, message", [
    ("{not json", "not valid JSON"),
    ("[1, 2]", "expected a JSON object, got list"),
    ('{"status": "done"}', "status 'done' is none of running, complete, failed"),
    ('{"ice_thickness_m": -1}', "ice_thickness_m must be a positive number, got -1"),
    ('{"floe_size_m": "30"}', "floe_size_m must be a positive number, got '30'"),
    ('{"results": [1]}', r"results must be an object, got \[1\]"),
    ('{"seed": 1.5}', "seed must be an integer, got 1.5"),
    ('{"hydrophone_xyz_m": [1, 2]}', r"hydrophone_xyz_m must be three numbers \[x, y, z\]"),
])
def test_a_bad_run_json_is_refused_naming_the_file_and_the_key(tmp_path, text, message):
    path = tmp_path / "run.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=rf"{path}: {message}"):
        read_run_json(path)


def test_what_a_caller_needs_and_a_complete_status(tmp_path):
    path = write_json(tmp_path / "run.json", {"status": "failed", "floe_size_m": 12.0,
                                              "failure": {"stage": "figures",
                                                          "reason": "no disk"}})
    assert read_run_json(path, needs=("floe_size_m",))["floe_size_m"] == 12.0
    with pytest.raises(ValueError, match="no seed, results"):
        read_run_json(path, needs=("seed", "results"))
    with pytest.raises(ValueError, match="status 'failed', not 'complete'.*failed in figures: "
                                         "no disk"):
        read_run_json(path, complete=True)
    with pytest.raises(ValueError, match="no such file"):
        read_run_json(tmp_path / "absent.json")


def test_completion_tells_a_failed_run_and_its_reason(tmp_path):
    for name in ("breaks.csv", "history.csv"):
        (tmp_path / name).write_text("x\n")
    write_json(tmp_path / "run.json", {"status": "failed", "acoustics": {"status": "done"},
                                       "failure": {"stage": "acoustics", "reason": "boom"}})
    info, reason = completion(tmp_path)
    assert info is None and "failed in acoustics: boom" in reason
    write_json(tmp_path / "run.json", {"status": "complete", "acoustics": {"status": "done"}})
    info, reason = completion(tmp_path)
    assert info is None and "pressure.npz missing" in reason
    with pytest.raises(ValueError, match="missing pressure.npz"):
        read_run(tmp_path)


def test_history_is_read_by_its_header_and_refused_by_line(tmp_path):
    path = tmp_path / "history.csv"
    path.write_text(",".join(HISTORY_COLUMNS) + "\n0.0,1,2,3,0,4,5\n0.1,6,7,8,1,9,10\n")
    history = read_history(path)
    assert list(history) == list(HISTORY_COLUMNS)
    assert history["jack_force_n"].tolist() == [1.0, 6.0]
    path.write_text("t_s,jack_force_n\n0.0,1\n0.1,2\n")
    assert read_history(path, needs=("t_s", "jack_force_n"))["t_s"].tolist() == [0.0, 0.1]
    with pytest.raises(ValueError, match="not a load history, no column.*cod_m"):
        read_history(path)
    path.write_text("t_s,jack_force_n\n0.0,1\n0.1,x\n")
    with pytest.raises(ValueError, match=rf"{path}:3: could not convert"):
        read_history(path, needs=("t_s",))
    path.write_text("t_s,jack_force_n\n")
    with pytest.raises(ValueError, match="no rows"):
        read_history(path, needs=("t_s",))
