"""The 12 m floe (notch 4 m, ice 1.75 m, 12 s): `yade yade_scripts/floe12m.py [options]`.

Same options as floe.py; these defaults only set the size and the output folder.
"""
import os
import sys

# YADE runs scripts with __file__ set to its own launcher; argv[0] is the script.
# The checkout's packages (icefloe here, icefrac_acoustics one level up) come first.
HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path[:0] = [HERE, os.path.dirname(HERE)]
from icefloe.cli import main   # noqa: E402

main(size=12.0, out="out/floe12m")
