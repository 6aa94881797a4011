"""Bad input stops before anything is built or written, naming the parameter."""
import os
import subprocess

import pytest

from icefloe.cli import spec_from_args
from icefloe.spec import FloeSpec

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
    # literal_eval reads 1e400 as inf: no number that is not finite passes
    (["--duration", "1e400"], "duration"),
    (["--size", "1e400"], "size"),
    (["--strength", "nan"], "strength"),
    (["--hydrophone", "32", "15", "1e400"], "hydrophone"),
])
def test_named_error(tmp_path, argv, name):
    out = tmp_path / "run"
    with pytest.raises(ValueError, match=rf"^{name}:"):
        spec_from_args(argv + ["--out", str(out)], {})
    assert not out.exists()


@pytest.mark.parametrize("name", ["acoustics", "figures", "energy"])
def test_switches_are_true_or_false(tmp_path, name):
    """A table could give 1 or 'no': YADE's eval would make them truthy, or text."""
    for value in (1, "no"):
        with pytest.raises(ValueError, match=rf"^{name}: must be True or False"):
            FloeSpec(**{name: value, "out": str(tmp_path / "r")}).check()


def test_output_folder_that_is_a_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    with pytest.raises(ValueError, match=r"^out:"):
        spec_from_args(["--out", str(f)], {})


def test_output_folder_that_cannot_be_made(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    with pytest.raises(ValueError, match=rf"^out: cannot make '{f}/a/b': {f} is a file"):
        spec_from_args(["--out", str(f / "a" / "b")], {})


def test_a_hydrophone_in_the_ice_is_refused_unless_no_record_is_made(tmp_path):
    """The 1.75 m ice of the default stack: a hydrophone 1 m deep is in it."""
    argv = ["--size", "3", "--hydrophone", "4.75", "1.5", "1.0", "--out", str(tmp_path / "r")]
    with pytest.raises(ValueError, match=r"^hydrophone: receiver depth 1.0 m is not in the "
                                         r"water \(1.75 m < z"):
        spec_from_args(argv, {})
    # a thicker ice moves the water down with it: the default 5 m is then in the ice
    with pytest.raises(ValueError, match=r"^hydrophone: receiver depth 5.0 m"):
        spec_from_args(["--thickness", "6", "--out", str(tmp_path / "r")], {})
    assert spec_from_args(argv + ["--no-acoustics"], {}).hydrophone == [4.75, 1.5, 1.0]


@pytest.mark.parametrize("argv", [["--size", "3", "--particles", "100000"],
                                  ["--size", "3", "--particles", "60"],
                                  ["--size", "30", "--lattice", "paper", "--particles", "6000"]])
def test_a_particle_count_that_cannot_fit_is_refused_before_any_packing(tmp_path, argv):
    """The spec's check alone refuses it (no packing is tried): a 3 m floe at
    0.375 m held 54 particles at most in five seeds of random addition, the
    bound is 59; the paper's lattice at 0.75 m on 30 m, 1,024 by default,
    packs at most 1,941 disks."""
    with pytest.raises(ValueError, match=r"^particles: .* do not fit on"):
        spec_from_args(argv + ["--out", str(tmp_path / "r")], {})


def test_defaults_follow_the_size(tmp_path):
    spec = spec_from_args(["--size", "12", "--out", str(tmp_path / "r")], {})
    assert spec.notch == pytest.approx(4.0)
    assert spec.hydrophone == [13.75, 6.0, 5.0]
    # the model's spacing is half the paper's: four times its 1,024 per 900 m²
    assert (spec.lmin, spec.lmax) == (0.375, 0.75)
    assert spec.particles == round(4096 * (12 / 30) ** 2)


@pytest.mark.parametrize("argv, name", [
    (["--size", "12", "--notch", "12"], "notch"),
    # more particles than fit 0.375 m apart, refused before any packing
    (["--size", "12", "--particles", "800"], "particles"),
    # found only when the packing is made: no particle on the notch faces for the jack
    (["--size", "3"], "jack_length"),
])
def test_yade_script_exits_with_the_message_and_writes_nothing(tmp_path, argv, name):
    out = tmp_path / "run"
    p = subprocess.run(["yade", "-n", "-x", os.path.join(ROOT, "yade_scripts", "floe.py"),
                        *argv, "--out", str(out)],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 2
    assert f"bad input: {name}:" in p.stderr
    assert not out.exists()


def test_every_option_says_what_it_is_in_its_unit_and_the_default_the_run_takes():
    """floe.py --help: each FloeSpec option described, with the script's (or
    the table's) default where it sets one, FloeSpec's otherwise."""
    from icefloe.cli import OPTION_HELP, parser
    text = " ".join(parser({"size": 12.0}).format_help().split())
    assert "floe side L, m (default 12.0)" in text
    assert "ice density, kg/m3 (default 900.0)" in text
    assert "notch length a0, m (default L/3) " in text        # it follows the size
    options = [a for a in parser()._actions if a.option_strings and a.dest != "help"]
    assert all(a.help for a in options)
    assert set(OPTION_HELP) <= {a.dest for a in options}
