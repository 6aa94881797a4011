"""A notched floating sea-ice floe cracked by a flat jack: the generic YADE script.

    yade -n -x yade_scripts/floe.py --size 30 --out out/floe30m [--seed 2 ...]
    yade-batch table.txt yade_scripts/floe.py      (columns named like FloeSpec fields)

Writes breaks.csv, history.csv, run.json, figures/ and the acoustic record in --out.
"""
import os
import sys

# YADE runs scripts with __file__ set to its own launcher; argv[0] is the script.
# The checkout's packages (icefloe here, icefrac_acoustics one level up) come first.
HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path[:0] = [HERE, os.path.dirname(HERE)]
from icefloe.cli import main   # noqa: E402

main()
