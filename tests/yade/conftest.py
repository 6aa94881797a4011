"""Running YADE scripts headless from the tests."""
import os
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def run_yade(script, *args, cwd, timeout=300):
    """``yade -n -x script args`` in ``cwd``; fail the test with YADE's output if it fails."""
    p = subprocess.run(["yade", "-n", "-x", script, *map(str, args)], capture_output=True,
                       text=True, timeout=timeout, cwd=cwd)
    if p.returncode != 0:
        pytest.fail(f"{os.path.basename(script)} failed ({p.returncode}):\n"
                    f"{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    return p


@pytest.fixture
def yade():
    return run_yade
