"""The 3 m floe (notch 1 m, ice 1.75 m, 12 s): `yade yade_scripts/floe3m.py [options]`.

Same options as floe.py.  At the model's 0.375 m spacing a 3 m floe would hold
about forty particles and a handful of notch-face particles for the jack, so
this floe uses half of it (lmin 0.1875 m, lmax 0.375 m: 164 particles; the
crack-band rule keeps the ice's fracture energy); override with --lmin/--lmax.
"""
import os
import sys

# YADE runs scripts with __file__ set to its own launcher; argv[0] is the script.
# The checkout's packages (icefloe here, icefrac_acoustics one level up) come first.
HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path[:0] = [HERE, os.path.dirname(HERE)]
from icefloe.cli import main   # noqa: E402

main(size=3.0, lmin=0.1875, lmax=0.375, out="out/floe3m")
