"""The 30 m floe (notch 10 m, ice 1.75 m, 12 s): `yade yade_scripts/floe30m.py [options]`.

Same options as floe.py; these defaults only set the size and the output folder.
"""
from icefloe.cli import main

main(size=30.0, out="out/floe30m")
