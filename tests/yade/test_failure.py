"""A stage that fails after the run has started leaves run.json saying so."""
import os
import subprocess

import numpy as np
import pytest

from conftest import HERE
from icefloe.model import prepare
from icefloe.record import RunRecord
from icefloe.spec import FloeSpec
from icefrac_acoustics.floerun import completion, read_run_json


def test_a_failing_acoustics_stage_leaves_the_run_failed_with_the_stage_and_reason(tmp_path):
    """The acoustics raise SystemExit (as their command line did); the
    simulation's files stay, and run.json says which stage failed and why."""
    out = tmp_path / "run"
    p = subprocess.run(["yade", "-n", "-x", os.path.join(HERE, "yade_failing.py"), str(out),
                        "--size", "3", "--lmin", "0.1875", "--lmax", "0.375",
                        "--duration", "0.05"], capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    assert p.returncode != 0
    info = read_run_json(out / "run.json")
    assert info["status"] == "failed"
    assert info["failure"] == {"stage": "acoustics",
                               "reason": "icefrac_acoustics: no record today"}
    assert "results" in info and (out / "breaks.csv").is_file()
    assert set(info["stages_s"]) == {"model_s", "scene_s", "simulate_s", "results_s",
                                     "figures_s"}
    record, reason = completion(out)
    assert record is None and "failed in acoustics: icefrac_acoustics: no record today" in reason


def test_an_interrupt_or_an_error_in_a_stage_is_recorded(tmp_path):
    spec = FloeSpec(size=3.0, lmin=0.1875, lmax=0.375, out=str(tmp_path / "r"),
                    acoustics=False).check()
    record = RunRecord(spec, prepare(spec), 0.1)
    record.start()
    assert read_run_json(tmp_path / "r" / "run.json")["status"] == "running"
    for error, reason in ((KeyboardInterrupt(), "interrupted"),
                          (ZeroDivisionError("division by zero"),
                           "ZeroDivisionError: division by zero")):
        with pytest.raises(type(error)):
            with record.stage("simulate"):
                raise error
        info = read_run_json(tmp_path / "r" / "run.json")
        assert info["status"] == "failed"
        assert info["failure"] == {"stage": "simulate", "reason": reason}


def test_a_run_that_peaks_in_its_first_updates_has_no_servo_error_and_keeps_its_results():
    """A run as short as a few servo updates (a quick try of the command)
    peaks at its last one: no update lies in (0.1 t_peak, t_peak] but the
    peak itself, or none at all, and the servo's error is not defined
    there; it is null in run.json, not a failure after the time loop."""
    from icefloe.record import servo_error
    ramp = {"t_s": np.array([0.0, 1e-4]), "cod_m": np.array([0.0, 1.1e-9]),
            "cod_target_m": np.array([0.0, 1e-9])}
    assert servo_error(ramp, 1e-4) == pytest.approx(0.1)
    assert servo_error(ramp, 5e-5) is None
    assert servo_error({name: values[:1] for name, values in ramp.items()}, 0.0) is None
