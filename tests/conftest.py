"""Make the checkout's own packages win over any installed copy."""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
for path in (ROOT, ROOT / "yade_scripts"):
    sys.path.insert(0, str(path))
