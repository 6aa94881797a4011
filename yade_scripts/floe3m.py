"""The 3 m floe (notch 1 m, ice 1.75 m, 12 s): `yade yade_scripts/floe3m.py [options]`.

Same options as floe.py.  At the model's 0.375 m spacing a 3 m floe would hold
about forty particles and a handful of notch-face particles for the jack, so
this floe uses half of it (lmin 0.1875 m, lmax 0.375 m: 164 particles; the
crack-band rule keeps the ice's fracture energy); override with --lmin/--lmax.
"""
from icefloe.cli import main

main(size=3.0, lmin=0.1875, lmax=0.375, out="out/floe3m")
