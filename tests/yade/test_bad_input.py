"""Bad input stops before anything is built or written, naming the parameter."""
import os
import subprocess

import pytest

from icefloe.cli import spec_from_args

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.mark.parametrize("argv, name", [
    (["--notch", "30"], "notch"),
    (["--size", "12", "--notch", "15"], "notch"),
    (["--lmin", "1.5", "--lmax", "1.5"], "lmin"),
    (["--thickness", "0"], "thickness"),
    (["--thickness", "-1.75"], "thickness"),
    (["--cod-rate", "0"], "cod_rate"),
    (["--cod-rate=-1e-3"], "cod_rate"),
    (["--seed", "1.5"], "seed"),
    (["--seed", "abc"], "seed"),
    (["--duration", "ten"], "duration"),
])
def test_named_error(tmp_path, argv, name):
    out = tmp_path / "run"
    with pytest.raises(ValueError, match=rf"^{name}:"):
        spec_from_args(argv + ["--out", str(out)], {})
    assert not out.exists()


def test_output_folder_that_is_a_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    with pytest.raises(ValueError, match=r"^out:"):
        spec_from_args(["--out", str(f)], {})


def test_defaults_follow_the_size(tmp_path):
    spec = spec_from_args(["--size", "12", "--out", str(tmp_path / "r")], {})
    assert spec.notch == pytest.approx(4.0)
    assert spec.hydrophone == [13.75, 6.0, 5.0]
    # the model's spacing is half the paper's: four times its 1,024 per 900 m²
    assert (spec.lmin, spec.lmax) == (0.375, 0.75)
    assert spec.particles == round(4096 * (12 / 30) ** 2)


@pytest.mark.parametrize("argv, name", [
    (["--size", "12", "--notch", "12"], "notch"),
    # found only when the packing is made: more particles than fit 0.375 m apart
    (["--size", "12", "--particles", "800"], "particles"),
])
def test_yade_script_exits_with_the_message_and_writes_nothing(tmp_path, argv, name):
    out = tmp_path / "run"
    p = subprocess.run(["yade", "-n", "-x", os.path.join(ROOT, "yade_scripts", "floe.py"),
                        *argv, "--out", str(out)],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode != 0
    assert f"bad input: {name}:" in p.stderr
    assert not out.exists()
