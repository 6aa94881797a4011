"""Run folders: completion, and their way from a worker to the client."""
import io
import json
import tarfile

import pytest

from icefrac_acoustics.floerun import completion
from icefrac_study.report import build_report
from icefrac_study.runfolder import is_staging, pack, unpack


def make_run(folder, status="complete", acoustics="done", files=("breaks.csv", "history.csv",
                                                                 "pressure.npz")):
    folder.mkdir(parents=True)
    for name in files:
        (folder / name).write_text(f"{name} of {folder.name}\n")
    (folder / "figures").mkdir()
    (folder / "figures" / "load_cod.png").write_bytes(b"\x89PNG")
    (folder / "run.json").write_text(json.dumps({"status": status,
                                                 "acoustics": {"status": acoustics}}))
    return folder


def test_completion_needs_the_mark_and_the_files_it_implies(tmp_path):
    assert completion(make_run(tmp_path / "a"))[0]["status"] == "complete"
    info, reason = completion(make_run(tmp_path / "b", status="running"))
    assert info is None and "status 'running'" in reason
    info, reason = completion(make_run(tmp_path / "c", files=("breaks.csv", "history.csv")))
    assert info is None and "pressure.npz missing" in reason
    assert completion(make_run(tmp_path / "d", acoustics="skipped",
                               files=("breaks.csv", "history.csv")))[0] is not None
    assert "no folder" in completion(tmp_path / "absent")[1]


def test_a_packed_run_unpacks_to_the_same_files_with_run_json_last(tmp_path):
    source = make_run(tmp_path / "worker" / "run")
    data = pack(source)
    with tarfile.open(fileobj=io.BytesIO(data)) as archive:
        assert archive.getnames()[-1] == "run.json"
    target = tmp_path / "client" / "runs" / "run"
    unpack(data, target)
    files = sorted(p.relative_to(source) for p in source.rglob("*") if p.is_file())
    assert sorted(p.relative_to(target) for p in target.rglob("*") if p.is_file()) == files
    for name in files:
        assert (target / name).read_bytes() == (source / name).read_bytes()
    assert [p.name for p in target.parent.iterdir()] == ["run"]  # no staging left


def test_unpack_replaces_an_old_folder_whole_and_only_with_a_complete_run(tmp_path):
    target = make_run(tmp_path / "runs" / "run", status="running")
    (target / "stale.txt").write_text("from a killed run")
    with pytest.raises(ValueError, match="not a complete run"):
        unpack(pack(make_run(tmp_path / "w1", status="running")), target)
    assert (target / "stale.txt").exists()  # untouched
    unpack(pack(make_run(tmp_path / "w2")), target)
    assert not (target / "stale.txt").exists()
    assert completion(target)[0] is not None
    assert [p.name for p in target.parent.iterdir()] == ["run"]


def test_unpack_refuses_members_outside_the_folder(tmp_path):
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as archive:
        info = tarfile.TarInfo("../escape.txt")
        info.size = 1
        archive.addfile(info, io.BytesIO(b"x"))
    with pytest.raises(ValueError, match="'../escape.txt' is not a plain file of the run"):
        unpack(buffer.getvalue(), tmp_path / "runs" / "run")
    assert not (tmp_path / "runs" / "escape.txt").exists()


def test_the_report_never_reads_a_folder_being_unpacked(tmp_path):
    staging = make_run(tmp_path / "runs" / ".run.incoming-1234abcd")
    assert is_staging(staging, tmp_path) and not is_staging(tmp_path / "runs" / "run", tmp_path)
    with pytest.raises(ValueError, match="no run folders"):
        build_report(tmp_path)
